// A randomized sample (the full set of 500+ is `zynqtag-bench pose`): distances
// 0.2 to 3 m, view angles up to 60 degrees, four intrinsics, with and without
// noise and distortion. zynqtag's pose against apriltag 3's and OpenCV's
// SOLVEPNP_IPPE_SQUARE on zynqtag's corners: mean and 95th percentile of the
// translation and rotation errors, and the ambiguity-flip rate.
#include <gtest/gtest.h>

#include <cstdio>

#include "pose_eval.hpp"

namespace {

TEST(PoseRandom, ZynqtagBestOrEqualOnTheSample) {
    zt::Detector det({"tag36h11"});
    const auto r = zt::eval::run_random(96, 2026, det);
    std::printf("%d frames: zynqtag detected %d, apriltag 3 detected %d, %d with all three poses\n",
                r.frames, r.zt_detected, r.at_detected, r.common);
    std::printf("%-22s %10s %10s %10s %10s %8s\n", "estimator", "mean t mm", "p95 t mm",
                "mean r deg", "p95 r deg", "flips");
    const std::pair<const char*, const zt::eval::Stats*> rows[] = {
        {"zynqtag", &r.zt}, {"apriltag 3", &r.at}, {"OpenCV IPPE_SQUARE", &r.cv}};
    for (const auto& [name, s] : rows)
        std::printf("%-22s %10.3f %10.3f %10.3f %10.3f %7.1f%%\n", name, s->mean_t(), s->p95_t(),
                    s->mean_r(), s->p95_r(), 100 * s->flip_rate());
    ASSERT_GE(r.common, 70);
    EXPECT_GE(r.zt_detected, r.at_detected - 2);
    // Best or equal on every figure; "equal" allows 2% (the sample is small).
    for (const zt::eval::Stats* o : {&r.at, &r.cv}) {
        EXPECT_LE(r.zt.mean_t(), o->mean_t() * 1.02);
        EXPECT_LE(r.zt.p95_t(), o->p95_t() * 1.02);
        EXPECT_LE(r.zt.mean_r(), o->mean_r() * 1.02);
        EXPECT_LE(r.zt.p95_r(), o->p95_r() * 1.02);
        EXPECT_LE(r.zt.flips, o->flips);
    }
}

}  // namespace
