// zt_render's camera degradations: the rolling shutter moves the ground truth
// exactly as it moves the pixels (checked by libapriltag's detector, which no
// one here wrote), JPEG, vignetting, shadows and shot noise change pixels as
// documented and never the truth, random tags lie inside the frame and apart
// and are real tags (libapriltag decodes them), and side occluders cut a tag's
// border but leave its data cells alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "apriltag_ref.hpp"
#include "render.hpp"
#include "zynqtag/error.hpp"

namespace {

zt::render::Scene one_tag(double rolling = 0) {
    zt::render::Scene s;
    s.camera = zt::CameraModel::from_vertical_fov(640, 480, 60);
    s.background = 128;
    s.supersample = 6;
    s.rolling_px = rolling;
    zt::render::TagSpec t;
    t.id = 11;
    t.size = 0.1;
    t.margin = 1;
    t.pose.R = zt::render::rotation_from_rvec(0.2, -0.3, 0.4);
    t.pose.t = {0.02, -0.01, 0.45};
    s.tags.push_back(t);
    return s;
}

double mean_abs_diff(const zt::Image<uint8_t>& a, const zt::Image<uint8_t>& b) {
    double sum = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            sum += std::abs(a.view().at(x, y) - b.view().at(x, y));
    return sum / (a.width() * a.height());
}

}  // namespace

TEST(RenderCamera, RollingShutterTruthFollowsThePixels) {
    const auto still = zt::render::render(one_tag(0));
    const auto moving = zt::render::render(one_tag(24));
    ASSERT_EQ(moving.truth.size(), 1u);
    const auto& t0 = still.truth[0];
    const auto& t1 = moving.truth[0];
    // The truth is sheared: each corner shifted by 24 (v - (H-1)/2) / H.
    for (int k = 0; k < 4; ++k) {
        const double v = t0.corners_opencv[k][1];
        EXPECT_NEAR(t1.corners_opencv[k][0] - t0.corners_opencv[k][0], 24 * (v - 239.5) / 480,
                    1e-9);
        EXPECT_DOUBLE_EQ(t1.corners_opencv[k][1], v);
    }
    // ... and the pixels are too: libapriltag's corners follow the sheared truth
    // (within its own spread, ~0.1 px) and not the still one (off by up to ~3 px).
    const auto at = zt::testing::apriltag_detect(moving.image, "tag36h11");
    ASSERT_EQ(at.size(), 1u);
    EXPECT_EQ(at[0].id, 11);
    double to_moving = 0, to_still = 0;
    for (int k = 0; k < 4; ++k) {
        to_moving = std::max(to_moving, std::hypot(at[0].corners[k][0] - t1.corners[k][0],
                                                   at[0].corners[k][1] - t1.corners[k][1]));
        to_still = std::max(to_still, std::hypot(at[0].corners[k][0] - t0.corners[k][0],
                                                 at[0].corners[k][1] - t0.corners[k][1]));
    }
    std::printf("libapriltag vs sheared truth %.3f px, vs still truth %.3f px\n", to_moving,
                to_still);
    EXPECT_LT(to_moving, 0.4);
    EXPECT_GT(to_still, 1.5);
}

TEST(RenderCamera, JpegChangesPixelsNotTruth) {
    auto s = one_tag();
    s.noise_sigma = 2;
    const auto raw = zt::render::render(s);
    s.jpeg_quality = 40;
    const auto jpg = zt::render::render(s);
    s.jpeg_quality = 95;
    const auto fine = zt::render::render(s);
    const double d40 = mean_abs_diff(raw.image, jpg.image),
                 d95 = mean_abs_diff(raw.image, fine.image);
    std::printf("mean |JPEG - raw|: quality 40 %.2f, quality 95 %.2f gray levels\n", d40, d95);
    EXPECT_GT(d40, d95);
    EXPECT_GT(d95, 0.1);
    EXPECT_LT(d40, 6);
    for (int k = 0; k < 4; ++k)
        EXPECT_EQ(raw.truth[0].corners[k], jpg.truth[0].corners[k]);
    s.jpeg_quality = 101;
    EXPECT_THROW(zt::render::render(s), zt::InvalidArgument);
}

TEST(RenderCamera, VignettingShadowsAndShotNoise) {
    zt::render::Scene s;
    s.camera = zt::CameraModel::from_vertical_fov(400, 300, 60);
    s.background = 200;
    s.supersample = 2;
    s.vignette = 0.5;
    auto r = zt::render::render(s);
    // gain 1 - 0.5 (r / half diagonal)^2: 1 at the centre, ~0.5 in the corners
    EXPECT_NEAR(r.image.view().at(200, 150), 200, 1);
    EXPECT_NEAR(r.image.view().at(0, 0),
                200 * (1 - 0.5 * (199.5 * 199.5 + 149.5 * 149.5) / (200.0 * 200 + 150 * 150)), 1);
    s.vignette = 0;
    s.shadows.push_back({{{100.25, -10}, {410, -10}, {410, 310}, {100.25, 310}}, 0.4});
    r = zt::render::render(s);
    EXPECT_EQ(r.image.view().at(50, 150), 200);
    EXPECT_EQ(r.image.view().at(300, 150), 80);
    // the pixel the outline crosses (x = 100: 99.5..100.5, a quarter in shadow):
    // 4 x 4 coverage
    EXPECT_NEAR(r.image.view().at(100, 150), 200 * (1 - 0.25 * 0.6), 1);
    // shot noise: variance read^2 + K * level
    s.shot_noise = 0.5;
    s.noise_sigma = 1;
    r = zt::render::render(s);
    auto var = [&](int x0, int x1) {
        double sum = 0, sq = 0;
        int n = 0;
        for (int y = 0; y < 300; ++y)
            for (int x = x0; x < x1; ++x) {
                const double v = r.image.view().at(x, y);
                sum += v;
                sq += v * v;
                ++n;
            }
        return sq / n - (sum / n) * (sum / n);
    };
    EXPECT_NEAR(var(0, 95), 1 + 0.5 * 200 + 1.0 / 12, 5);
    EXPECT_NEAR(var(110, 400), 1 + 0.5 * 80 + 1.0 / 12, 2.5);
}

TEST(RenderCamera, RandomTagsAreInsideApartAndReal) {
    zt::render::Scene s;
    s.camera = zt::CameraModel::from_vertical_fov(1920, 1080, 45);
    s.background = 120;
    s.supersample = 4;
    zt::render::add_clutter(s, 100, 3);
    const int n = zt::render::add_random_tags(s, "tag36h11", 60, 20, 80, 40, 5);
    ASSERT_EQ(n, 60);
    const auto r = zt::render::render(s);
    std::vector<int> ids;
    for (const auto& t : r.truth) {
        EXPECT_TRUE(t.in_image);
        EXPECT_TRUE(t.facing);
        ids.push_back(t.id);
    }
    std::sort(ids.begin(), ids.end());
    EXPECT_EQ(std::unique(ids.begin(), ids.end()), ids.end()) << "ids repeat";
    for (std::size_t i = 0; i < r.truth.size(); ++i)
        for (std::size_t j = 0; j < i; ++j) {
            const auto& a = r.truth[i].center;
            const auto& b = r.truth[j].center;
            const double side = std::hypot(r.truth[i].corners[0][0] - r.truth[i].corners[1][0],
                                           r.truth[i].corners[0][1] - r.truth[i].corners[1][1]);
            EXPECT_GT(std::hypot(a[0] - b[0], a[1] - b[1]), side * 0.6) << i << " " << j;
        }
    // Real tags: libapriltag finds nearly all of them where the truth says.
    int found = 0;
    for (const auto& d : zt::testing::apriltag_detect(r.image, "tag36h11"))
        for (const auto& t : r.truth)
            if (t.id == d.id &&
                std::hypot(d.center[0] - t.center[0], d.center[1] - t.center[1]) < 1)
                ++found;
    std::printf("libapriltag finds %d of the 60 random tags\n", found);
    EXPECT_GE(found, 57);
}

TEST(RenderCamera, SideOccludersCutTheBorderNotTheData) {
    zt::render::Scene s;
    s.camera = zt::CameraModel::from_vertical_fov(400, 400, 60);
    s.background = 128;
    s.supersample = 4;
    zt::render::TagSpec t;
    t.id = 3;
    t.size = 0.1;
    t.margin = 1;
    t.pose.t = {0, 0, 0.1 * s.camera.fy / 240};  // fronto-parallel, 240 px across the border
    s.tags.push_back(t);
    const auto clean = zt::render::render(s);
    zt::render::add_side_occluders(s, 3, 255, 9);
    ASSERT_EQ(s.occluders.size(), 3u);
    const auto cut = zt::render::render(s);
    EXPECT_FALSE(clean.truth[0].occluded);
    EXPECT_TRUE(cut.truth[0].occluded);
    // Border square: corners[3] (top left) .. corners[1] (bottom right), 8 cells
    // of 30 px. Data cells (1..7) untouched; the border band (cells -1..1) cut.
    const double x0 = cut.truth[0].corners_opencv[3][0], y0 = cut.truth[0].corners_opencv[3][1];
    const double cell = 30;
    int data_changed = 0, band_changed = 0;
    for (int y = 0; y < 400; ++y)
        for (int x = 0; x < 400; ++x) {
            const double cu = (x - x0) / cell, cv = (y - y0) / cell;
            const bool changed = clean.image.view().at(x, y) != cut.image.view().at(x, y);
            if (cu > 1.05 && cu < 6.95 && cv > 1.05 && cv < 6.95)
                data_changed += changed;
            else if (cu > -1 && cu < 9 && cv > -1 && cv < 9)
                band_changed += changed;
        }
    EXPECT_EQ(data_changed, 0);
    EXPECT_GT(band_changed, 3 * 0.6 * 30 * 2 * 30 * 0.5);  // three bars, 0.6 x 2 cells
}
