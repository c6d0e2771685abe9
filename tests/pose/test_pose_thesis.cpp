// The thesis's 33 Appendix cases (thesis_cases.txt), rendered with zt_render,
// detected with zynqtag's detector, posed with zt::estimate_tag_pose; side by
// side with the thesis's own values and apriltag 3 (its detector and
// estimate_tag_pose). Targets: every case detected, translation error <= 1 mm,
// each rotation angle error <= 0.5 degree, mean errors no larger than
// apriltag 3's. Prints the table docs/pose.md carries.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "pose_eval.hpp"

#ifndef ZT_THESIS_CASES
#error "ZT_THESIS_CASES must name tests/pose/thesis_cases.txt"
#endif

namespace {

TEST(PoseThesis, AllCasesWithinOneMillimetreAndHalfADegree) {
    const auto cases = zt::eval::load_thesis_cases(ZT_THESIS_CASES);
    ASSERT_EQ(cases.size(), 33u);
    zt::Detector det({"tag36h11"});
    double sum_zt_t = 0, sum_at_t = 0, sum_zt_r = 0, sum_at_r = 0, max_zt_t = 0, max_zt_a = 0;
    int detected = 0, at_detected = 0;
    std::printf(
        "| case | truth x y z (m) | truth p r y (deg) | thesis x y z | thesis p r y | thesis "
        "err t (mm) / angle (deg) | zynqtag x y z | zynqtag p r y | zynqtag err t (mm) / "
        "angle (deg) | apriltag 3 err t (mm) / angle (deg) |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& c : cases) {
        const auto f = zt::eval::render_thesis_case(c);
        const auto m = zt::eval::evaluate(f, det);
        const auto g = zt::camera_in_tag(f.gt);
        const double th_t = std::sqrt(std::pow(c.thesis[0] - g.thesis_xyz[0], 2) +
                                      std::pow(c.thesis[1] - g.thesis_xyz[1], 2) +
                                      std::pow(c.thesis[2] - g.thesis_xyz[2], 2));
        const double th_a =
            std::max({std::abs(c.thesis[3] - g.pitch_deg), std::abs(c.thesis[4] - g.roll_deg),
                      std::abs(c.thesis[5] - g.yaw_deg)});
        std::printf(
            "| %s | %.4f %.4f %.4f | %.1f %.1f %.1f | %.4f %.4f %.4f | %.3f %.3f %.3f | "
            "%.1f / %.2f |",
            c.table.c_str(), g.thesis_xyz[0], g.thesis_xyz[1], g.thesis_xyz[2], g.pitch_deg + 0.0,
            g.roll_deg + 0.0, g.yaw_deg + 0.0, c.thesis[0], c.thesis[1], c.thesis[2], c.thesis[3],
            c.thesis[4], c.thesis[5], th_t * 1e3, th_a);
        if (m.zt.ok)
            std::printf(" %.4f %.4f %.4f | %.3f %.3f %.3f | %.3f / %.3f |", m.zt.cam.thesis_xyz[0],
                        m.zt.cam.thesis_xyz[1], m.zt.cam.thesis_xyz[2], m.zt.cam.pitch_deg,
                        m.zt.cam.roll_deg, m.zt.cam.yaw_deg, m.zt.t_err_m * 1e3,
                        *std::max_element(m.zt.angle_err_deg.begin(), m.zt.angle_err_deg.end()));
        else
            std::printf(" missed | missed | missed |");
        if (m.at.ok)
            std::printf(" %.3f / %.3f |\n", m.at.t_err_m * 1e3,
                        *std::max_element(m.at.angle_err_deg.begin(), m.at.angle_err_deg.end()));
        else
            std::printf(" missed |\n");
        EXPECT_TRUE(m.zt.ok) << "case " << c.table << " not detected by zynqtag";
        if (m.zt.ok) {
            ++detected;
            EXPECT_LE(m.zt.t_err_m, 1e-3) << "case " << c.table;
            for (double a : m.zt.angle_err_deg)
                EXPECT_LE(a, 0.5) << "case " << c.table;
            sum_zt_t += m.zt.t_err_m;
            sum_zt_r += m.zt.rot_err_deg;
            max_zt_t = std::max(max_zt_t, m.zt.t_err_m);
            for (double a : m.zt.angle_err_deg)
                max_zt_a = std::max(max_zt_a, a);
        }
        if (m.at.ok) {
            ++at_detected;
            sum_at_t += m.at.t_err_m;
            sum_at_r += m.at.rot_err_deg;
        }
    }
    std::printf(
        "zynqtag: %d/33 detected, mean translation error %.3f mm (max %.3f), mean rotation "
        "error %.3f deg (max angle error %.3f)\n",
        detected, sum_zt_t / std::max(1, detected) * 1e3, max_zt_t * 1e3,
        sum_zt_r / std::max(1, detected), max_zt_a);
    std::printf(
        "apriltag 3: %d/33 detected, mean translation error %.3f mm, mean rotation error "
        "%.3f deg\n",
        at_detected, sum_at_t / std::max(1, at_detected) * 1e3,
        sum_at_r / std::max(1, at_detected));
    EXPECT_EQ(detected, 33);
    if (at_detected > 0 && detected > 0) {
        EXPECT_LE(sum_zt_t / detected, sum_at_t / at_detected);
        EXPECT_LE(sum_zt_r / detected, sum_at_r / at_detected);
    }
}

}  // namespace
