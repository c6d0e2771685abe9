// The fixed-point pipeline against a floating-point one built from OpenCV:
// GaussianBlur with the same sigma and 7x7 window, central differences,
// cv::magnitude and cv::phase. Reports and bounds the differences.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <zynqtag/cpu_planes.hpp>

namespace {

struct Diff {
    double mag_max = 0, mag_mean = 0, theta_max = 0, theta_mean = 0;
    long strong = 0;
};

// Magnitudes compared in gray levels per two pixels (our Q9.4 / 16); angles in
// degrees where the float gradient is at least `strong_mag` gray levels.
Diff compare(const cv::Mat& gray, double sigma, double strong_mag) {
    cv::Mat f, blurred, gx, gy, mag, phase;
    gray.convertTo(f, CV_32F);
    if (sigma > 0)
        cv::GaussianBlur(f, blurred, cv::Size(7, 7), sigma, sigma, cv::BORDER_REPLICATE);
    else
        blurred = f;
    const cv::Mat kx = (cv::Mat_<float>(1, 3) << -1, 0, 1);
    cv::filter2D(blurred, gx, CV_32F, kx, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    cv::filter2D(blurred, gy, CV_32F, kx.t(), cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    cv::magnitude(gx, gy, mag);
    cv::phase(gx, gy, phase, true);

    zt::PlaneSet planes;
    planes.resize(gray.cols, gray.rows);
    zt::CpuPlanes().compute(
        {gray.data, gray.cols, gray.rows, static_cast<std::ptrdiff_t>(gray.step)},
        zt::blur_coefs_for_sigma(sigma), planes.out());
    Diff d;
    double msum = 0, tsum = 0;
    for (int y = 0; y < gray.rows; ++y)
        for (int x = 0; x < gray.cols; ++x) {
            const double m = planes.mag.view().at(x, y) / 16.0;
            // Coefficient rounding (1/1024) makes an error that scales with the
            // gradient; B's rounding (1/16 gray level) one that does not.
            const double dm = std::fabs(m - mag.at<float>(y, x));
            d.mag_max = std::fmax(d.mag_max, dm - 0.005 * mag.at<float>(y, x));
            msum += dm;
            if (mag.at<float>(y, x) >= strong_mag) {
                double dt = std::fabs(planes.theta.view().at(x, y) * 360.0 / 65536.0 -
                                      phase.at<float>(y, x));
                dt = std::fmin(dt, 360.0 - dt);
                d.theta_max = std::fmax(d.theta_max, dt);
                tsum += dt;
                ++d.strong;
            }
        }
    d.mag_mean = msum / (double(gray.rows) * gray.cols);
    d.theta_mean = d.strong ? tsum / d.strong : 0;
    return d;
}

cv::Mat test_scene(int kind) {
    cv::Mat img(480, 640, CV_8U);
    std::mt19937 rng(99 + kind);
    if (kind == 0) {
        cv::randu(img, 0, 256);
    } else {
        // a tag-like scene: dark squares on a bright background, rotated, with mild noise
        img.setTo(200);
        for (int i = 0; i < 12; ++i) {
            const cv::RotatedRect r(cv::Point2f(60.f + 45.f * i, 100.f + 25.f * (i % 5)),
                                    cv::Size2f(30.f + 3.f * i, 30.f + 3.f * i), 7.f * i);
            cv::Point2f p[4];
            r.points(p);
            std::vector<cv::Point> poly(p, p + 4);
            cv::fillConvexPoly(img, poly, cv::Scalar(30 + 5 * i), cv::LINE_AA);
        }
        cv::Mat noise(img.size(), CV_8S);
        cv::randn(noise, 0, 3);
        cv::add(img, noise, img, cv::noArray(), CV_8U);
    }
    return img;
}

TEST(AccuracyVsOpenCV, MagnitudeAndTheta) {
    for (int kind = 0; kind < 2; ++kind) {
        for (double sigma : {0.0, 0.8, 1.5}) {
            const Diff d = compare(test_scene(kind), sigma, 32.0);
            std::printf(
                "%s sigma %.1f: |mag diff| - 0.5%% of mag: max %.3f; |mag diff| mean %.4f gray "
                "levels; "
                "|theta diff| max %.3f mean %.4f deg over %ld strong pixels\n",
                kind ? "tag scene" : "noise    ", sigma, d.mag_max, d.mag_mean, d.theta_max,
                d.theta_mean, d.strong);
            // Bounds: quantisation of B to 1/16 gray level and of the
            // coefficients to 1/1024 (see docs/pixel-pipeline.md, "Accuracy").
            EXPECT_LE(d.mag_max, 0.5);
            EXPECT_LE(d.mag_mean, 0.25);
            EXPECT_LE(d.theta_max, 0.75);
            EXPECT_LE(d.theta_mean, 0.1);
            EXPECT_GT(d.strong, 1000);
        }
    }
}

}  // namespace
