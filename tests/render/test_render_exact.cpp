// zt_render's sampler against exact pixel integrals, its camera model against
// OpenCV's, and its input checks.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>

#include "families.hpp"
#include "render.hpp"
#include "zynqtag/error.hpp"

namespace {

// A fronto-parallel tag maps to axis-aligned cells, so each pixel's exact value
// is a sum of rectangle overlaps.
TEST(RenderExact, FrontoParallelMatchesAnalyticIntegral) {
    zt::render::Scene s;
    s.camera = zt::CameraModel::from_vertical_fov(160, 120, 60);
    s.background = 100;
    s.black = 10;
    s.white = 240;
    zt::render::TagSpec t;
    t.family = "tag36h11";
    t.id = 42;
    t.size = 0.1;
    t.pose.t = {0.00317, -0.00213, 0.4137};  // edges at irregular fractions
    s.tags.push_back(t);

    apriltag_family_t* fam = zt::render::family("tag36h11");
    image_u8_t* im = apriltag_to_image(fam, 42);
    const int tw = fam->total_width, wab = fam->width_at_border, b0 = (tw - wab) / 2;
    const double cell = t.size / wab;
    // Image x of tag-plane coordinate a (OpenCV convention).
    auto ix = [&](double a) { return s.camera.fx * (a + t.pose.t[0]) / t.pose.t[2] + s.camera.cx; };
    auto iy = [&](double b) { return s.camera.fy * (b + t.pose.t[1]) / t.pose.t[2] + s.camera.cy; };
    cv::Mat exact(120, 160, CV_64F);
    for (int y = 0; y < 120; ++y)
        for (int x = 0; x < 160; ++x) {
            double covered = 0, sum = 0;
            for (int cv_ = 0; cv_ < tw; ++cv_)
                for (int cu = 0; cu < tw; ++cu) {
                    const double x0 = ix((cu - b0) * cell - t.size / 2);
                    const double x1 = ix((cu + 1 - b0) * cell - t.size / 2);
                    const double y0 = iy((cv_ - b0) * cell - t.size / 2);
                    const double y1 = iy((cv_ + 1 - b0) * cell - t.size / 2);
                    const double ox = std::max(0.0, std::min(x1, x + 0.5) - std::max(x0, x - 0.5));
                    const double oy = std::max(0.0, std::min(y1, y + 0.5) - std::max(y0, y - 0.5));
                    const double g =
                        s.black + (s.white - s.black) * im->buf[cv_ * im->stride + cu] / 255.0;
                    covered += ox * oy;
                    sum += ox * oy * g;
                }
            exact.at<double>(y, x) = sum + (1 - covered) * s.background;
        }
    free(im->buf);
    free(im);

    double prev_mean = 1e9;
    for (int S : {4, 16, 64}) {
        s.supersample = S;
        const auto r = zt::render::render(s);
        double max_d = 0, mean_d = 0;
        for (int y = 0; y < 120; ++y)
            for (int x = 0; x < 160; ++x) {
                const double d = std::abs(r.image.view().at(x, y) - exact.at<double>(y, x));
                max_d = std::max(max_d, d);
                mean_d += d / (120 * 160);
            }
        std::printf("S=%2d: max |render - exact| %.3f, mean %.4f gray levels\n", S, max_d, mean_d);
        // A grid of S x S points misplaces an edge by at most 1/(2S) pixel; a
        // pixel meets at most two edges per axis; plus 0.5 for rounding.
        EXPECT_LE(max_d, (s.white - s.black) * 2.0 / S + 0.5);
        EXPECT_LT(mean_d, prev_mean);
        prev_mean = mean_d;
    }
    EXPECT_LT(prev_mean, 0.3);  // S = 64: rounding only, nearly
}

TEST(RenderExact, CornersMatchOpenCVProjectionWithDistortion) {
    zt::render::Scene s;
    s.camera = zt::CameraModel::parse("600,610,330.5,245.25,-0.28,0.09,0.001,-0.0015,-0.01");
    s.camera.width = 640;
    s.camera.height = 480;
    zt::render::TagSpec t;
    t.size = 0.08;
    t.pose.R = zt::render::rotation_from_rvec(0.3, -0.2, 0.7);
    t.pose.t = {0.05, -0.03, 0.35};
    s.tags.push_back(t);
    s.supersample = 2;
    const auto r = zt::render::render(s);
    std::vector<cv::Point3d> obj = {
        {-0.04, 0.04, 0}, {0.04, 0.04, 0}, {0.04, -0.04, 0}, {-0.04, -0.04, 0}};
    cv::Mat R(3, 3, CV_64F, const_cast<double*>(t.pose.R.data())), rvec;
    cv::Rodrigues(R, rvec);
    const cv::Mat tvec = (cv::Mat_<double>(3, 1) << 0.05, -0.03, 0.35);
    const cv::Mat K = (cv::Mat_<double>(3, 3) << 600, 0, 330.5, 0, 610, 245.25, 0, 0, 1);
    const cv::Mat D = (cv::Mat_<double>(1, 5) << -0.28, 0.09, 0.001, -0.0015, -0.01);
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, rvec, tvec, K, D, img);
    for (int k = 0; k < 4; ++k) {
        EXPECT_NEAR(r.truth[0].corners_opencv[k][0], img[k].x, 1e-9);
        EXPECT_NEAR(r.truth[0].corners_opencv[k][1], img[k].y, 1e-9);
        EXPECT_DOUBLE_EQ(r.truth[0].corners[k][0], img[k].x + 0.5);
    }
    // unproject inverts project across the field.
    for (double u = 0; u < 640; u += 37)
        for (double v = 0; v < 480; v += 29) {
            double x, y, u2, v2;
            ASSERT_TRUE(s.camera.unproject(u, v, x, y));
            s.camera.project(x, y, u2, v2);
            EXPECT_NEAR(u2, u, 1e-9);
            EXPECT_NEAR(v2, v, 1e-9);
        }
}

TEST(RenderExact, GroundTruthPosesAreConsistent) {
    zt::render::Scene s;
    s.camera = zt::CameraModel::from_vertical_fov(640, 480, 60);
    zt::render::TagSpec t;
    t.pose.R = zt::render::rotation_from_rvec(0.2, 0.4, -1.0);
    t.pose.t = {0.01, 0.02, 0.5};
    s.tags.push_back(t);
    s.occluders.push_back({{{300, 200}, {340, 200}, {340, 240}, {300, 240}}, 50});
    s.supersample = 1;
    const auto r = zt::render::render(s);
    const auto& c = r.truth[0].camera_pose;
    // Camera in the tag frame, mapped back by the tag pose, is the origin.
    for (int i = 0; i < 3; ++i) {
        double v = t.pose.t[i];
        for (int k = 0; k < 3; ++k)
            v += t.pose.R[3 * i + k] * c.t[k];
        EXPECT_NEAR(v, 0, 1e-12);
    }
    EXPECT_TRUE(r.truth[0].facing);
    EXPECT_TRUE(r.truth[0].occluded);
    EXPECT_TRUE(r.truth[0].in_image);
    EXPECT_EQ(r.image.view().at(320, 220), 50);
}

TEST(RenderExact, BadInputThrows) {
    auto base = [] {
        zt::render::Scene s;
        s.camera = zt::CameraModel::from_vertical_fov(64, 48, 60);
        s.tags.push_back({});
        return s;
    };
    auto s = base();
    s.tags[0].family = "tag99h99";
    EXPECT_THROW(zt::render::render(s), zt::InvalidArgument);
    s = base();
    s.tags[0].id = 587;
    EXPECT_THROW(zt::render::render(s), zt::InvalidArgument);
    s = base();
    s.tags[0].size = 0;
    EXPECT_THROW(zt::render::render(s), zt::InvalidArgument);
    s = base();
    s.camera.fx = -1;
    EXPECT_THROW(zt::render::render(s), zt::InvalidArgument);
    s = base();
    s.camera.width = 0;
    EXPECT_THROW(zt::render::render(s), zt::InvalidArgument);
    s = base();
    s.occluders.push_back({{{1, 1}, {2, 2}}, 0});
    EXPECT_THROW(zt::render::render(s), zt::InvalidArgument);
    s = base();
    s.supersample = 0;
    EXPECT_THROW(zt::render::render(s), zt::InvalidArgument);
    EXPECT_THROW(zt::CameraModel::parse("1,2,3"), zt::InvalidArgument);
    EXPECT_THROW(zt::CameraModel::parse("500,500,x,240"), zt::InvalidArgument);
    s = base();
    s.background_image = "/nonexistent/picture.png";
    EXPECT_THROW(zt::render::render(s), zt::IoError);
}

}  // namespace
