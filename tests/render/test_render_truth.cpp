// zt_render's ground truth against libapriltag's own detector, on clean renders
// of every family at random poses. The mean signed offset between apriltag 3's
// corners and the ground truth pins down its pixel convention (centre of the
// top-left pixel at (0.5, 0.5)) and corner order: it is a few hundredths of a
// pixel. Individual apriltag 3 corners scatter by up to ~0.25 px even on
// fronto-parallel tags (its edge refinement samples the nearest pixels), so the
// per-corner figure checked here is the RMS; the renderer's own exactness is
// proven against analytic pixel integrals in test_render_exact.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "apriltag_ref.hpp"
#include "render.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Stats {
    double max_err = 0, sum_dx = 0, sum_dy = 0, sum_sq = 0;
    int n = 0;
    std::vector<double> errs;
    double median() {
        std::sort(errs.begin(), errs.end());
        return errs.empty() ? 0 : errs[errs.size() / 2];
    }
    void add(double dx, double dy) {
        errs.push_back(std::hypot(dx, dy));
        max_err = std::max(max_err, std::hypot(dx, dy));
        sum_dx += dx;
        sum_dy += dy;
        sum_sq += dx * dx + dy * dy;
        ++n;
    }
    double rms() const { return std::sqrt(sum_sq / n); }
};

Stats g_all;  // pooled over the families

zt::render::Pose random_pose(std::mt19937& rng, double z) {
    std::uniform_real_distribution<double> ang(-30, 30), roll(-180, 180), off(-0.03, 0.03);
    const auto Rt = zt::render::rotation_from_rvec(ang(rng) * kPi / 180, ang(rng) * kPi / 180, 0);
    const auto Rz = zt::render::rotation_from_rvec(0, 0, roll(rng) * kPi / 180);
    zt::render::Pose p;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            double v = 0;
            for (int k = 0; k < 3; ++k)
                v += Rt[3 * r + k] * Rz[3 * k + c];
            p.R[3 * r + c] = v;
        }
    p.t = {off(rng), off(rng), z};
    return p;
}

class RenderTruth : public ::testing::TestWithParam<std::string> {};

TEST_P(RenderTruth, CornersMatchApriltag3) {
    const std::string family = GetParam();
    std::mt19937 rng(12345);
    Stats st;
    int missed = 0;
    const int kRenders = 12;
    for (int i = 0; i < kRenders; ++i) {
        zt::render::Scene s;
        s.camera = zt::CameraModel::from_vertical_fov(640, 480, 60);
        zt::render::TagSpec t;
        t.family = family;
        const auto info = zt::render::family_info(family);
        t.id = (7 * i + 1) % info.ncodes;
        // The whole tag (data outside the border included) spans 0.12 m.
        t.size = 0.12 * info.width_at_border / info.total_width;
        t.margin = 1;
        t.pose = random_pose(rng, 0.3 + 0.03 * i);
        s.tags.push_back(t);
        s.supersample = 16;
        s.black = 20;
        s.white = 235;
        const auto r = zt::render::render(s);
        ASSERT_TRUE(r.truth[0].in_image);
        bool found = false;
        for (const auto& d : zt::testing::apriltag_detect(r.image, family)) {
            if (d.id != t.id)
                continue;
            found = true;
            for (int k = 0; k < 4; ++k) {
                const double dx = d.corners[k][0] - r.truth[0].corners[k][0];
                const double dy = d.corners[k][1] - r.truth[0].corners[k][1];
                st.add(dx, dy);
                g_all.add(dx, dy);
            }
            EXPECT_LT(
                std::hypot(d.center[0] - r.truth[0].center[0], d.center[1] - r.truth[0].center[1]),
                0.3);
        }
        missed += found ? 0 : 1;
    }
    EXPECT_EQ(missed, 0);
    ASSERT_GT(st.n, 0);
    std::printf(
        "%-16s %3d corners: mean offset (%+.4f, %+.4f) px, median %.4f px, rms %.4f px, max %.4f "
        "px\n",
        family.c_str(), st.n, st.sum_dx / st.n, st.sum_dy / st.n, st.median(), st.rms(),
        st.max_err);
    EXPECT_LT(st.median(), 0.1);
    // The ground truth: no systematic offset. The scatter is apriltag 3's.
    EXPECT_LT(std::abs(st.sum_dx / st.n), 0.03);
    EXPECT_LT(std::abs(st.sum_dy / st.n), 0.03);
    EXPECT_LT(st.rms(), 0.15);
    EXPECT_LT(st.max_err, 0.5);
}

INSTANTIATE_TEST_SUITE_P(Families, RenderTruth,
                         ::testing::Values("tag36h11", "tag25h9", "tag16h5", "tagStandard41h12",
                                           "tagCircle21h7", "tagStandard52h13", "tag36h10",
                                           "tagCircle49h12", "tagCustom48h12"));

// Runs after the families (gtest runs suites in declaration order within a
// binary; under ctest each test is its own process, so it re-renders a pool).
TEST(RenderTruthPooled, MeanOffsetBelowTwoHundredths) {
    if (g_all.n == 0) {
        std::mt19937 rng(777);
        for (int i = 0; i < 30; ++i) {
            zt::render::Scene s;
            s.camera = zt::CameraModel::from_vertical_fov(640, 480, 60);
            zt::render::TagSpec t;
            t.id = i;
            t.margin = 1;
            t.pose = random_pose(rng, 0.3 + 0.01 * i);
            s.tags.push_back(t);
            s.supersample = 16;
            const auto r = zt::render::render(s);
            for (const auto& d : zt::testing::apriltag_detect(r.image, "tag36h11"))
                if (d.id == t.id)
                    for (int k = 0; k < 4; ++k)
                        g_all.add(d.corners[k][0] - r.truth[0].corners[k][0],
                                  d.corners[k][1] - r.truth[0].corners[k][1]);
        }
    }
    ASSERT_GE(g_all.n, 100);
    std::printf("pooled %d corners: mean offset (%+.4f, %+.4f) px, rms %.4f px\n", g_all.n,
                g_all.sum_dx / g_all.n, g_all.sum_dy / g_all.n, g_all.rms());
    EXPECT_LT(std::abs(g_all.sum_dx / g_all.n), 0.02);
    EXPECT_LT(std::abs(g_all.sum_dy / g_all.n), 0.02);
    EXPECT_LT(g_all.rms(), 0.15);
}

}  // namespace
