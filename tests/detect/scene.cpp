#include "scene.hpp"

#include <stdexcept>

#include <zynqtag/family.hpp>

namespace zt_test {

apriltag_family_t* family(const std::string& name) {
    return zt::apriltag_family_of(name);
}

cv::Matx33d homography(const std::array<cv::Point2d, 4>& src,
                       const std::array<cv::Point2d, 4>& dst) {
    std::vector<cv::Point2f> s, d;
    cv::Mat A(8, 8, CV_64F), b(8, 1, CV_64F);
    for (int k = 0; k < 4; k++) {
        const double x = src[k].x, y = src[k].y, u = dst[k].x, v = dst[k].y;
        const double r0[8] = {x, y, 1, 0, 0, 0, -x * u, -y * u};
        const double r1[8] = {0, 0, 0, x, y, 1, -x * v, -y * v};
        for (int j = 0; j < 8; j++) {
            A.at<double>(2 * k, j) = r0[j];
            A.at<double>(2 * k + 1, j) = r1[j];
        }
        b.at<double>(2 * k) = u;
        b.at<double>(2 * k + 1) = v;
    }
    cv::Mat h;
    cv::solve(A, b, h, cv::DECOMP_LU);
    return cv::Matx33d(h.at<double>(0), h.at<double>(1), h.at<double>(2), h.at<double>(3),
                       h.at<double>(4), h.at<double>(5), h.at<double>(6), h.at<double>(7), 1.0);
}

Corners place(double cx, double cy, double side, double rot, double tilt, double tilt_axis) {
    // tag corners in tag coordinates (apriltag order), scaled to pixels
    const double tc[4][2] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};
    const double f = 3 * side;  // focal length = distance: side pixels when frontal
    Corners out;
    for (int k = 0; k < 4; k++) {
        double x = tc[k][0] * side / 2, y = tc[k][1] * side / 2, z = 0;
        // rotate in plane
        double xr = x * std::cos(rot) - y * std::sin(rot),
               yr = x * std::sin(rot) + y * std::cos(rot);
        // tilt about an in-plane axis at angle tilt_axis: rotate so the axis is x,
        // rotate about x, rotate back
        const double ca = std::cos(tilt_axis), sa = std::sin(tilt_axis);
        double u = xr * ca + yr * sa, v = -xr * sa + yr * ca;
        double v2 = v * std::cos(tilt), z2 = v * std::sin(tilt);
        x = u * ca - v2 * sa;
        y = u * sa + v2 * ca;
        z = z2;
        const double Z = f + z;
        out[k] = {cx + f * x / Z, cy + f * y / Z};
    }
    return out;
}

namespace {

cv::Mat texture(int w, int h, std::mt19937& rng) {
    cv::Mat small(std::max(2, h / 16), std::max(2, w / 16), CV_8UC1);
    cv::randu(small, 40, 220);
    cv::Mat big;
    cv::resize(small, big, cv::Size(w, h), 0, 0, cv::INTER_CUBIC);
    cv::Mat n(h, w, CV_8UC1);
    cv::randn(n, 0, 12);
    (void)rng;
    cv::Mat out;
    cv::add(big, n, out, cv::noArray(), CV_8UC1);
    return out;
}

void finish(cv::Mat& img, const SceneOptions& o, std::mt19937& rng) {
    if (o.blur_sigma > 0)
        cv::GaussianBlur(img, img, cv::Size(0, 0), o.blur_sigma);
    if (o.noise_sigma > 0) {
        cv::Mat f;
        img.convertTo(f, CV_32F);
        cv::Mat n(img.size(), CV_32F);
        cv::theRNG().state = rng();
        cv::randn(n, 0, o.noise_sigma);
        f += n;
        f.convertTo(img, CV_8U);
    }
}

}  // namespace

cv::Mat render(const std::vector<TagPlacement>& tags, const SceneOptions& o) {
    std::mt19937 rng(o.seed);
    const int S = o.supersample;
    cv::Mat canvas;
    if (o.background >= 0) {
        canvas = cv::Mat(o.height * S, o.width * S, CV_8UC1, cv::Scalar(o.background));
    } else {
        cv::resize(texture(o.width, o.height, rng), canvas, cv::Size(o.width * S, o.height * S), 0,
                   0, cv::INTER_LINEAR);
    }
    for (const TagPlacement& t : tags) {
        apriltag_family_t* fam = family(t.family);
        image_u8_t* im = apriltag_to_image(fam, t.id);
        const int T = fam->total_width, W = fam->width_at_border;
        const double b = (T - W) / 2.0;
        cv::Mat tag(im->height, im->width, CV_8UC1, im->buf, im->stride);
        // tag coords -> output continuous coords
        const std::array<cv::Point2d, 4> tc = {cv::Point2d(-1, 1), {1, 1}, {1, -1}, {-1, -1}};
        std::array<cv::Point2d, 4> dst;
        for (int k = 0; k < 4; k++)
            dst[k] = {t.corners[k][0], t.corners[k][1]};
        const cv::Matx33d Hgt = homography(tc, dst);
        // OpenCV src index s -> continuous s + 0.5 -> tag coords 2 (u - b) / W - 1
        const cv::Matx33d G(2.0 / W, 0, 2.0 * (0.5 - b) / W - 1, 0, 2.0 / W,
                            2.0 * (0.5 - b) / W - 1, 0, 0, 1);
        // output continuous -> supersampled OpenCV index: c * S - 0.5
        const cv::Matx33d D(S, 0, -0.5, 0, S, -0.5, 0, 0, 1);
        const cv::Matx33d M = D * Hgt * G;
        cv::warpPerspective(tag, canvas, M, canvas.size(), cv::INTER_NEAREST,
                            cv::BORDER_TRANSPARENT);
        image_u8_destroy(im);
    }
    cv::Mat img;
    cv::resize(canvas, img, cv::Size(o.width, o.height), 0, 0, cv::INTER_AREA);
    finish(img, o, rng);
    return img;
}

cv::Mat render_clutter(const SceneOptions& o) {
    std::mt19937 rng(o.seed);
    const int S = 4;
    cv::Mat canvas;
    cv::resize(texture(o.width, o.height, rng), canvas, cv::Size(o.width * S, o.height * S));
    std::uniform_real_distribution<double> U(0, 1);
    for (int i = 0; i < 60; i++) {
        const double cx = U(rng) * o.width * S, cy = U(rng) * o.height * S;
        const double side = (10 + U(rng) * 80) * S, rot = U(rng) * 6.283;
        std::vector<cv::Point> pts;
        for (int k = 0; k < 4; k++) {
            const double a = rot + k * 1.5708;
            pts.emplace_back(static_cast<int>(cx + side / 1.414 * std::cos(a)),
                             static_cast<int>(cy + side / 1.414 * std::sin(a)));
        }
        const int dark = static_cast<int>(U(rng) * 60), light = 170 + static_cast<int>(U(rng) * 80);
        const int kind = i % 4;
        if (kind == 0) {
            cv::fillConvexPoly(canvas, pts, cv::Scalar(dark));
        } else if (kind == 1) {
            // a dark square with a random 4x4 checker inside: tag-like
            cv::fillConvexPoly(canvas, pts, cv::Scalar(dark));
            for (int gy = 0; gy < 4; gy++)
                for (int gx = 0; gx < 4; gx++) {
                    if (U(rng) < 0.5)
                        continue;
                    std::vector<cv::Point> c;
                    const double s = side / 6;
                    for (int k = 0; k < 4; k++) {
                        const double lx = -side / 2 + s * (1 + gx + ((k == 1 || k == 2) ? 1 : 0));
                        const double ly = -side / 2 + s * (1 + gy + (k >= 2 ? 1 : 0));
                        const double r = rot + 0.7854;
                        c.emplace_back(static_cast<int>(cx + lx * std::cos(r) - ly * std::sin(r)),
                                       static_cast<int>(cy + lx * std::sin(r) + ly * std::cos(r)));
                    }
                    cv::fillConvexPoly(canvas, c, cv::Scalar(light));
                }
        } else if (kind == 2) {
            cv::polylines(canvas, pts, true, cv::Scalar(light), 3 * S);
        } else {
            cv::line(canvas, pts[0], pts[2], cv::Scalar(U(rng) < 0.5 ? dark : light), 2 * S);
        }
    }
    cv::Mat img;
    cv::resize(canvas, img, cv::Size(o.width, o.height), 0, 0, cv::INTER_AREA);
    finish(img, o, rng);
    return img;
}

}  // namespace zt_test
