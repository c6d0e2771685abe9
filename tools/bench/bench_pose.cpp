// zynqtag-bench pose: pose accuracy side by side (zynqtag, apriltag 3's
// estimate_tag_pose on its own detections, OpenCV solvePnP IPPE_SQUARE on
// zynqtag's corners) on the thesis's 33 cases and on a randomized set
// (default 512 frames), plus the time of one pose solve.
//
//   zynqtag-bench pose [--frames N] [--seed S] [--json] [--rounds N]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/calib3d.hpp>
#include <string>

#include "bench.hpp"
#include "cli.hpp"
#include "pose_eval.hpp"
#include "zynqtag/error.hpp"

#ifndef ZT_THESIS_CASES
#error "ZT_THESIS_CASES must name tests/pose/thesis_cases.txt"
#endif

namespace {

int g_frames = 512;
uint32_t g_seed = 1;

void options(CLI::App& app) {
    app.add_option("--frames", g_frames, "frames of the randomized set")
        ->type_name("N")
        ->check(zt::tools::range(4, 1e6, true));
    app.add_option("--seed", g_seed, "seed of the randomized set")->type_name("S");
}

int bench_pose(const zt::bench::Args& args) {
    const int frames = g_frames;
    const uint32_t seed = g_seed;
    zt::bench::Report rep("pose");
    zt::Detector det({"tag36h11"});

    // The thesis's cases.
    const auto cases = zt::eval::load_thesis_cases(ZT_THESIS_CASES);
    zt::eval::Stats th_zt, th_at;
    double max_zt_t = 0, max_zt_a = 0, max_at_t = 0, max_at_a = 0;
    int th_det = 0, th_at_det = 0;
    zt::eval::Frame timing_frame;
    for (const auto& c : cases) {
        auto f = zt::eval::render_thesis_case(c);
        const auto m = zt::eval::evaluate(f, det);
        if (m.zt.ok) {
            ++th_det;
            th_zt.add(m.zt);
            max_zt_t = std::max(max_zt_t, m.zt.t_err_m * 1e3);
            for (double a : m.zt.angle_err_deg)
                max_zt_a = std::max(max_zt_a, a);
        }
        if (m.at.ok) {
            ++th_at_det;
            th_at.add(m.at);
            max_at_t = std::max(max_at_t, m.at.t_err_m * 1e3);
            for (double a : m.at.angle_err_deg)
                max_at_a = std::max(max_at_a, a);
        }
        if (c.table == "6.33")
            timing_frame = std::move(f);
    }
    rep.info("thesis cases", std::to_string(cases.size()) + " (Appendix, 640x480, 60 deg FOV)");
    // One column set for every row: the thesis rows have no flips column
    // meaning beyond the same definition (rotation error > 5 degrees).
    auto row = [&](const std::string& name, int detected, const zt::eval::Stats& s, double max_a) {
        rep.row(name,
                {{"detected", detected},
                 {"mean_t_mm", s.mean_t()},
                 {"p95_t_mm", s.p95_t()},
                 {"max_t_mm", s.t_mm.empty() ? 0 : *std::max_element(s.t_mm.begin(), s.t_mm.end())},
                 {"mean_rot_deg", s.mean_r()},
                 {"p95_rot_deg", s.p95_r()},
                 {"max_angle_deg", max_a},
                 {"flip_rate", s.flip_rate()}});
    };
    row("thesis zynqtag", th_det, th_zt, max_zt_a);
    row("thesis apriltag3", th_at_det, th_at, max_at_a);
    rep.target("thesis: all 33 detected", th_det == static_cast<int>(cases.size()));
    rep.target("thesis: translation <= 1 mm in every case", max_zt_t <= 1.0);
    rep.target("thesis: each angle <= 0.5 deg in every case", max_zt_a <= 0.5);
    rep.target("thesis: mean errors <= apriltag 3's",
               th_zt.mean_t() <= th_at.mean_t() && th_zt.mean_r() <= th_at.mean_r());

    // The randomized set.
    const auto r = zt::eval::run_random(frames, seed, det);
    rep.info("random frames", std::to_string(r.frames) + " (seed " + std::to_string(seed) +
                                  "; zynqtag detected " + std::to_string(r.zt_detected) +
                                  ", apriltag 3 " + std::to_string(r.at_detected) + ", compared " +
                                  std::to_string(r.common) + ")");
    const std::pair<const char*, const zt::eval::Stats*> rows[] = {
        {"random zynqtag", &r.zt}, {"random apriltag3", &r.at}, {"random opencv_ippe_sq", &r.cv}};
    const int detected[] = {r.zt_detected, r.at_detected, r.zt_detected};
    for (int k = 0; k < 3; ++k)
        row(rows[k].first, detected[k], *rows[k].second, std::nan(""));
    for (const auto& [name, s] : {rows[1], rows[2]}) {
        const std::string o = name + 7;
        rep.ratio("mean t: zynqtag / " + o, r.zt.mean_t() / s->mean_t());
        rep.ratio("p95 t: zynqtag / " + o, r.zt.p95_t() / s->p95_t());
        rep.ratio("mean rot: zynqtag / " + o, r.zt.mean_r() / s->mean_r());
        rep.ratio("p95 rot: zynqtag / " + o, r.zt.p95_r() / s->p95_r());
    }
    // "Equal" within 2%: both zynqtag and OpenCV reach the same minimum of the
    // same reprojection error, so they differ only by solver round-off and
    // the (rare) choice between two minima.
    for (const auto& [name, s] : {rows[1], rows[2]}) {
        const std::string o = name + 7;
        rep.target("random: zynqtag best or equal (2%) vs " + o,
                   r.zt.mean_t() <= 1.02 * s->mean_t() && r.zt.p95_t() <= 1.02 * s->p95_t() &&
                       r.zt.mean_r() <= 1.02 * s->mean_r() && r.zt.p95_r() <= 1.02 * s->p95_r() &&
                       r.zt.flips <= s->flips);
    }

    // Time of one pose solve from four corners (the thesis's case 6.33).
    const auto& dets = det.detect(timing_frame.image.view());
    if (!dets.empty()) {
        std::array<zt::Vec2, 4> c;
        for (int k = 0; k < 4; ++k)
            c[static_cast<std::size_t>(k)] = {dets[0].corners[k][0], dets[0].corners[k][1]};
        const zt::CameraModel cam = timing_frame.cam;
        const double h = timing_frame.tag_size / 2;
        const std::vector<cv::Point3d> obj = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
        std::vector<cv::Point2d> img;
        for (const auto& p : c)
            img.emplace_back(p[0] - 0.5, p[1] - 0.5);
        const cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
        volatile double sink = 0;
        const auto t = zt::bench::compare(
            {{"zynqtag estimate_tag_pose",
              [&] {
                  for (int i = 0; i < 100; ++i)
                      sink = sink + zt::estimate_tag_pose(c, timing_frame.tag_size, cam).best.error;
              }},
             {"opencv solvePnP IPPE_SQUARE",
              [&] {
                  for (int i = 0; i < 100; ++i) {
                      cv::Mat rv, tv;
                      cv::solvePnP(obj, img, K, cv::noArray(), rv, tv, false,
                                   cv::SOLVEPNP_IPPE_SQUARE);
                      sink = sink + tv.at<double>(2);
                  }
              }}},
            args.rounds > 0 ? args.rounds : 30);
        char b[200];
        std::snprintf(b, sizeof b, "zynqtag %.1f us, OpenCV IPPE_SQUARE %.1f us per pose (median)",
                      t[0].median_ms * 10, t[1].median_ms * 10);
        rep.info("solve time", b);
        rep.info("solve time note",
                 "zynqtag solves both minima and refines each by LM through "
                 "the distortion model; IPPE_SQUARE is closed form");
        rep.ratio("solve time: zynqtag / opencv", t[0].median_ms / t[1].median_ms);
    }
    rep.print(args.json);
    return rep.all_targets_met() ? 0 : 1;
}

}  // namespace

ZT_BENCH_MODE_OPTIONS("pose",
                      "pose accuracy: thesis cases + randomized set vs apriltag 3 and OpenCV",
                      bench_pose, options);
