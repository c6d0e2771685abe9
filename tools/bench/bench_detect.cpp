// zynqtag-bench detect: the same 640x480 frames (rendered tags over clutter)
// through zynqtag's CPU pipeline (CPU planes + detection), zynqtag's detection
// alone on precomputed planes (the CPU's share when the FPGA makes the
// planes), and libapriltag (apriltag 3) at quad_decimate 1 and 2, all on the
// same number of threads (--threads, default 1), side by side in one run;
// then each one's per-stage times.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/detector.hpp>

#include "bench.hpp"
#include "cli.hpp"
#include "render.hpp"

extern "C" {
#include <apriltag.h>
#include <common/timeprofile.h>
#include <tag36h11.h>
}

namespace {

int g_threads = 1;

void options(CLI::App& app) {
    app.add_option("--threads", g_threads, "threads of zynqtag's and apriltag's detectors")
        ->type_name("N")
        ->check(zt::tools::range(1, 64, true));
}

std::vector<zt::Image<uint8_t>> make_frames(int n) {
    std::vector<zt::Image<uint8_t>> frames;
    for (int f = 0; f < n; f++) {
        zt::render::Scene s;
        s.camera = zt::CameraModel::from_vertical_fov(640, 480, 60);
        s.supersample = 3;
        s.noise_sigma = 2;
        s.seed = static_cast<uint32_t>(f + 1);
        s.background = 150;
        // clutter: rotated dark and light rectangles
        for (int i = 0; i < 30; i++) {
            const double cx = std::fmod(97.0 * i + 31.0 * f, 640.0),
                         cy = std::fmod(53.0 * i + 17.0 * f, 480.0);
            const double a = 0.37 * i + f, r = 8 + (i * 7) % 40;
            zt::render::Polygon p;
            for (int k = 0; k < 4; k++)
                p.points.push_back(
                    {cx + r * std::cos(a + k * 1.5708), cy + r * std::sin(a + k * 1.5708)});
            p.gray = (i % 3 == 0) ? 40 : (i % 3 == 1 ? 220 : 90);
            s.clutter.push_back(p);
        }
        for (int t = 0; t < 5; t++) {
            zt::render::TagSpec tag;
            tag.id = 10 * f + t;
            tag.size = 0.1;
            tag.margin = 1;
            const double x = -0.3 + 0.15 * t, y = (t % 2 ? 0.12 : -0.12), z = 0.6 + 0.25 * t;
            tag.pose.R = zt::render::rotation_from_rvec(0.4 * std::sin(f + t),
                                                        0.5 * std::cos(f + 2 * t), 0.3 * t);
            tag.pose.t = {x * z / 0.8, y * z / 0.8, z};
            s.tags.push_back(tag);
        }
        frames.push_back(zt::render::render(s).image);
    }
    return frames;
}

struct Apriltag {
    apriltag_family_t* fam = nullptr;
    apriltag_detector_t* td = nullptr;
    explicit Apriltag(float decimate) {
        fam = tag36h11_create();
        td = apriltag_detector_create();
        apriltag_detector_add_family_bits(td, fam, 2);
        td->quad_decimate = decimate;
        td->nthreads = g_threads;
    }
    ~Apriltag() {
        apriltag_detector_destroy(td);
        tag36h11_destroy(fam);
    }
    int detect(const zt::Image<uint8_t>& f) {
        image_u8_t im = {f.width(), f.height(), static_cast<int32_t>(f.stride()),
                         const_cast<uint8_t*>(f.data())};
        zarray_t* d = apriltag_detector_detect(td, &im);
        const int n = zarray_size(d);
        apriltag_detections_destroy(d);
        return n;
    }
    // per-stage milliseconds of the last frame, from apriltag's timeprofile
    std::vector<std::pair<std::string, double>> stages() const {
        std::vector<std::pair<std::string, double>> out;
        int64_t last = td->tp->utime;
        for (int i = 0; i < zarray_size(td->tp->stamps); i++) {
            timeprofile_entry* e;
            zarray_get_volatile(td->tp->stamps, i, &e);
            out.emplace_back(e->name, (e->utime - last) / 1000.0);
            last = e->utime;
        }
        return out;
    }
};

int run(const zt::bench::Args& args) {
    const int rounds = args.rounds > 0 ? args.rounds : 30;
    const std::vector<zt::Image<uint8_t>> frames = make_frames(4);
    std::vector<zt::PlaneSet> planes(frames.size());
    const zt_blur_coefs k = zt::blur_coefs_for_sigma(0.8);
    for (size_t i = 0; i < frames.size(); i++) {
        planes[i].resize(frames[i].width(), frames[i].height());
        zt::CpuPlanes().compute(frames[i].view(), k, planes[i].out());
    }
    zt::DetectorParams dp;
    dp.threads = g_threads;
    zt::Detector full({"tag36h11"}, dp), alone({"tag36h11"}, dp);
    Apriltag at1(1), at2(2);
    size_t n1 = 0, n2 = 0, n3 = 0, n4 = 0;
    int found[4] = {0, 0, 0, 0};
    const std::vector<zt::bench::Candidate> c = {
        {"zynqtag CPU planes + detection",
         [&] {
             found[0] = static_cast<int>(full.detect(frames[n1++ % frames.size()].view()).size());
         }},
        {"zynqtag detection on planes",
         [&] {
             const size_t i = n2++ % frames.size();
             found[1] = static_cast<int>(alone.detect(frames[i].view(), planes[i].in()).size());
         }},
        {"apriltag 3, quad_decimate 1",
         [&] { found[2] = at1.detect(frames[n3++ % frames.size()]); }},
        {"apriltag 3, quad_decimate 2",
         [&] { found[3] = at2.detect(frames[n4++ % frames.size()]); }},
    };
    const auto t = zt::bench::compare(c, rounds);

    // per-stage figures: one more pass over the frames, mean per frame
    const int S = zt::DetectorStats::kStages;
    std::vector<double> zs(S, 0.0), zs_alone(S, 0.0);
    std::vector<std::pair<std::string, double>> a1, a2;
    int zfound = 0, a1found = 0, a2found = 0;
    for (size_t i = 0; i < frames.size(); i++) {
        zfound += static_cast<int>(full.detect(frames[i].view()).size());
        for (int s = 0; s < S; s++)
            zs[s] += full.stats().stage_ms[s] / frames.size();
        alone.detect(frames[i].view(), planes[i].in());
        for (int s = 0; s < S; s++)
            zs_alone[s] += alone.stats().stage_ms[s] / frames.size();
        a1found += at1.detect(frames[i]);
        a2found += at2.detect(frames[i]);
        auto acc = [&](std::vector<std::pair<std::string, double>>& dst, const Apriltag& a) {
            const auto st = a.stages();
            if (dst.empty())
                for (const auto& e : st)
                    dst.emplace_back(e.first, 0.0);
            for (size_t j = 0; j < st.size() && j < dst.size(); j++)
                dst[j].second += st[j].second / frames.size();
        };
        acc(a1, at1);
        acc(a2, at2);
    }

    zt::bench::Report r("detect");
    r.info("frames", std::to_string(frames.size()) +
                         " x 640x480 GREY, 5 tag36h11 tags each (zt_render) over clutter");
    r.info("threads", std::to_string(g_threads) + " (zynqtag threads, apriltag nthreads)");
    r.info("rounds", rounds);
    r.info("tags found over the frames (of " + std::to_string(5 * frames.size()) + ")",
           "zynqtag " + std::to_string(zfound) + ", apriltag d1 " + std::to_string(a1found) +
               ", apriltag d2 " + std::to_string(a2found));
    for (size_t i = 0; i < c.size(); i++)
        r.row(c[i].name,
              {{"median_ms", t[i].median_ms}, {"min_ms", t[i].min_ms}, {"p90_ms", t[i].p90_ms}});
    for (int s = 0; s < S; s++)
        r.row(std::string("  zynqtag stage ") + zt::DetectorStats::kStageNames[s],
              {{"full_ms", zs[s]}, {"on_planes_ms", zs_alone[s]}});
    for (const auto& e : a1)
        r.row("  apriltag d1 stage " + e.first, {{"ms", e.second}});
    for (const auto& e : a2)
        r.row("  apriltag d2 stage " + e.first, {{"ms", e.second}});
    const double at1ms = t[2].median_ms;
    r.ratio("zynqtag CPU pipeline / apriltag d1", t[0].median_ms / at1ms);
    r.ratio("zynqtag detection alone / apriltag d1", t[1].median_ms / at1ms);
    r.ratio("zynqtag CPU pipeline / apriltag d2", t[0].median_ms / t[3].median_ms);
    r.ratio("zynqtag detection alone / apriltag d2", t[1].median_ms / t[3].median_ms);
    r.target("zynqtag CPU pipeline no slower than apriltag 3 at quad_decimate 1",
             t[0].median_ms <= at1ms);
    r.target("zynqtag detection alone <= 0.4 x apriltag 3 at quad_decimate 1",
             t[1].median_ms <= 0.4 * at1ms);
    r.print(args.json);
    return r.all_targets_met() ? 0 : 1;
}

}  // namespace

ZT_BENCH_MODE_OPTIONS(
    "detect", "AprilTag detection: zynqtag (CPU planes + detection, detection alone) vs apriltag 3",
    run, options);
