// zt_render's effects and scene composition do what they say: noise of the
// asked sigma, blur and motion blur that spread edges (motion only along its
// direction), the illumination gradient's gain, occluders and clutter, the
// nearer of two overlapping tags, the blank back of a tag, PGM and PNG files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>

#include "render.hpp"
#include "zynqtag/error.hpp"

namespace {

zt::render::Scene flat(int w = 200, int h = 150) {
    zt::render::Scene s;
    s.camera = zt::CameraModel::from_vertical_fov(w, h, 60);
    s.background = 100;
    s.supersample = 4;
    return s;
}

int px(const zt::render::Rendered& r, int x, int y) {
    return r.image.view().at(x, y);
}

TEST(RenderEffects, NoiseHasTheAskedSigma) {
    auto s = flat();
    s.noise_sigma = 4;
    s.seed = 7;
    const auto r = zt::render::render(s);
    double sum = 0, sq = 0;
    const int n = 200 * 150;
    for (int y = 0; y < 150; ++y)
        for (int x = 0; x < 200; ++x) {
            sum += px(r, x, y);
            sq += px(r, x, y) * px(r, x, y);
        }
    const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
    EXPECT_NEAR(mean, 100, 0.2);
    EXPECT_NEAR(sd, std::sqrt(16 + 1.0 / 12), 0.15);  // plus rounding's 1/12
    // Same seed, same picture; another seed, another.
    const auto r2 = zt::render::render(s);
    EXPECT_EQ(0, std::memcmp(r.image.data(), r2.image.data(), r.image.bytes()));
    s.seed = 8;
    const auto r3 = zt::render::render(s);
    EXPECT_NE(0, std::memcmp(r.image.data(), r3.image.data(), r.image.bytes()));
}

// A vertical edge: occluder over the left half.
zt::render::Scene edge() {
    auto s = flat();
    s.occluders.push_back({{{-10, -10}, {99.5, -10}, {99.5, 160}, {-10, 160}}, 20});
    return s;
}

int edge_width(const zt::render::Rendered& r, int y) {  // pixels strictly between the levels
    int n = 0;
    for (int x = 80; x < 120; ++x)
        n += px(r, x, y) > 22 && px(r, x, y) < 98 ? 1 : 0;
    return n;
}

TEST(RenderEffects, BlurAndMotionSpreadEdges) {
    auto s = edge();
    const auto sharp = zt::render::render(s);
    EXPECT_EQ(px(sharp, 99, 75), 20);
    EXPECT_EQ(px(sharp, 100, 75), 100);  // the edge is on a pixel boundary
    EXPECT_EQ(edge_width(sharp, 75), 0);
    s.blur_sigma = 2;
    EXPECT_GE(edge_width(zt::render::render(s), 75), 6);
    s.blur_sigma = 0;
    s.motion_px = 8;
    s.motion_deg = 0;  // along x: across the vertical edge
    EXPECT_GE(edge_width(zt::render::render(s), 75), 6);
    s.motion_deg = 90;  // along y: parallel to it, no spread
    EXPECT_EQ(edge_width(zt::render::render(s), 75), 0);
}

TEST(RenderEffects, IlluminationGradient) {
    auto s = flat();
    s.illum_gx = 0.4;
    const auto r = zt::render::render(s);
    // gain = 1 + 0.4 (u + 0.5 - W/2) / W
    EXPECT_NEAR(px(r, 0, 75), 100 * (1 + 0.4 * (0.5 - 100) / 200), 0.6);
    EXPECT_NEAR(px(r, 199, 75), 100 * (1 + 0.4 * (199.5 - 100) / 200), 0.6);
    EXPECT_EQ(px(r, 5, 0), px(r, 5, 149));
}

TEST(RenderEffects, NearerTagHidesFartherAndBackIsBlank) {
    auto s = flat(320, 240);
    s.black = 0;
    s.white = 255;
    zt::render::TagSpec near_tag, far_tag;
    near_tag.id = 1;
    near_tag.size = 0.05;
    near_tag.pose.t = {0, 0, 0.4};
    far_tag.id = 2;
    far_tag.size = 0.2;
    far_tag.pose.t = {0, 0, 0.8};
    s.tags = {far_tag, near_tag};
    const auto both = zt::render::render(s);
    s.tags = {near_tag};
    const auto near_only = zt::render::render(s);
    // Where the near tag is, the picture is the near tag alone.
    const auto& c = near_only.truth[0].corners;
    for (int y = static_cast<int>(c[2][1]) + 2; y < static_cast<int>(c[0][1]) - 2; ++y)
        for (int x = static_cast<int>(c[0][0]) + 2; x < static_cast<int>(c[1][0]) - 2; ++x)
            ASSERT_EQ(px(both, x, y), px(near_only, x, y)) << x << "," << y;
    EXPECT_TRUE(both.truth[0].facing);
    // Turned around (180 degrees about y): the camera sees the blank back.
    near_tag.pose.R = zt::render::rotation_from_rvec(0, 3.14159265358979323846, 0);
    s.tags = {near_tag};
    const auto back = zt::render::render(s);
    EXPECT_FALSE(back.truth[0].facing);
    EXPECT_EQ(px(back, 160, 120), 255);
}

TEST(RenderEffects, ClutterUnderTagsOccludersOver) {
    auto s = flat(320, 240);
    zt::render::TagSpec t;
    t.size = 0.1;
    t.pose.t = {0, 0, 0.5};
    s.tags = {t};
    s.clutter.push_back({{{0, 0}, {320, 0}, {320, 240}, {0, 240}}, 33});
    const auto r = zt::render::render(s);
    EXPECT_EQ(px(r, 5, 5), 33);      // clutter shows where no tag is
    EXPECT_NE(px(r, 160, 120), 33);  // the tag lies over it
    EXPECT_FALSE(r.truth[0].occluded);
    s.occluders.push_back({{{150, 110}, {170, 110}, {170, 130}, {150, 130}}, 77});
    const auto o = zt::render::render(s);
    EXPECT_EQ(px(o, 160, 120), 77);
    EXPECT_TRUE(o.truth[0].occluded);
}

TEST(RenderEffects, WritesPgmAndPng) {
    auto s = flat();
    s.noise_sigma = 10;
    const auto r = zt::render::render(s);
    for (const char* ext : {".pgm", ".png"}) {
        const std::string path = ::testing::TempDir() + "render_out" + ext;
        zt::render::write_image(path, r.image);
        const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
        ASSERT_EQ(m.type(), CV_8UC1) << ext;
        ASSERT_EQ(m.cols, 200);
        for (int y = 0; y < 150; ++y)
            ASSERT_EQ(0, std::memcmp(m.ptr(y), r.image.view().row(y), 200)) << ext;
    }
    EXPECT_THROW(zt::render::write_image("/nonexistent/dir/x.png", r.image), zt::IoError);
}

}  // namespace
