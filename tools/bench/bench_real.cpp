// zynqtag-bench real: detection on what cameras produce. For each image set
// (the real frames of ../shared/real and rendered sets with camera
// degradations, tools/render/image_sets.hpp): the tags zynqtag, apriltag 3 at
// quad_decimate 1 and apriltag 3 at quad_decimate 2 find, the tags one finds
// and the other misses (same id, same place), false detections, and the
// steady-state time per frame of each, one thread, the same frames, timed in
// one run with the candidates interleaved (zt::bench::compare).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>
#include <zynqtag/family.hpp>

#include "bench.hpp"
#include "cli.hpp"
#include "image_sets.hpp"

extern "C" {
#include <apriltag.h>
}

namespace {

using zt::sets::ImageSet;
using zt::sets::Tag;

struct Found {
    std::vector<Tag> tags;    // true detections
    std::vector<Tag> falses;  // false ones
};

// apriltag 3 at its defaults (2 corrected bits, or 1 for the families whose
// quick-decode table would take gigabytes), one thread.
struct Apriltag {
    apriltag_detector_t* td = nullptr;
    Apriltag(const std::string& family, float decimate) {
        apriltag_family_t* fam = zt::apriltag_family_of(family);
        td = apriltag_detector_create();
        apriltag_detector_add_family_bits(td, fam, fam->ncodes > 4000 ? 1 : 2);
        td->quad_decimate = decimate;
        td->nthreads = 1;
    }
    ~Apriltag() { apriltag_detector_destroy(td); }
    Apriltag(const Apriltag&) = delete;
    Apriltag& operator=(const Apriltag&) = delete;
    zarray_t* run(const zt::Image<uint8_t>& f) {
        image_u8_t im = {f.width(), f.height(), static_cast<int32_t>(f.stride()),
                         const_cast<uint8_t*>(f.data())};
        return apriltag_detector_detect(td, &im);
    }
    std::vector<Tag> detect(const zt::Image<uint8_t>& f) {
        zarray_t* d = run(f);
        std::vector<Tag> out;
        for (int i = 0; i < zarray_size(d); ++i) {
            apriltag_detection_t* x;
            zarray_get(d, i, &x);
            out.push_back(zt::sets::tag_of(x->id, x->p, x->c));
            out.back().hamming = x->hamming;
            out.back().margin = x->decision_margin;
        }
        apriltag_detections_destroy(d);
        return out;
    }
};

Found split(const ImageSet& set, const zt::sets::Frame& f, const std::vector<Tag>& all) {
    Found r;
    for (const Tag& t : all)
        (zt::sets::is_true(set, f, t) ? r.tags : r.falses).push_back(t);
    return r;
}

struct SetResult {
    std::string name, what;
    int frames = 0, truth = 0;
    int zt = 0, at1 = 0, at2 = 0;   // tags found
    int zt_only = 0, at1_only = 0;  // zynqtag vs apriltag 3 at decimate 1
    int zt_false = 0, at1_false = 0, at2_false = 0;
    bool refused = false;  // zynqtag refused a frame
    std::string refusal;
    double zt_ms = -1, at1_ms = -1, at2_ms = -1;  // per frame, minimum of the rounds
    double zt_med = -1, at1_med = -1, at2_med = -1;
};

void print_tag(const char* what, const std::string& frame, const Tag& t) {
    std::printf(
        "    %-28s %-26s id %4d at (%7.1f, %7.1f), side %5.1f px, hamming %d, margin %.0f\n",
        frame.c_str(), what, t.id, t.center[0], t.center[1], t.side, t.hamming, t.margin);
}

SetResult measure(const ImageSet& set, int rounds, bool list) {
    SetResult r;
    r.name = set.name;
    r.what = set.what;
    r.frames = static_cast<int>(set.frames.size());
    zt::Detector det({set.family});
    Apriltag a1(set.family, 1), a2(set.family, 2);
    if (list)
        std::printf("  %s (%s):\n", set.name.c_str(), set.family.c_str());
    for (const auto& f : set.frames) {
        r.truth += static_cast<int>(f.truth.size());
        std::vector<Tag> zall;
        try {
            for (const zt::Detection& d : det.detect(f.image.view())) {
                zall.push_back(zt::sets::tag_of(d.id, d.corners, d.center));
                zall.back().hamming = d.hamming;
                zall.back().margin = d.margin;
            }
        } catch (const std::exception& e) {
            r.refused = true;
            r.refusal = f.name + ": " + e.what();
            if (list)
                std::printf("    %-28s zynqtag refused it: %s\n", f.name.c_str(), e.what());
        }
        const Found z = split(set, f, zall), A1 = split(set, f, a1.detect(f.image)),
                    A2 = split(set, f, a2.detect(f.image));
        r.zt += static_cast<int>(z.tags.size());
        r.at1 += static_cast<int>(A1.tags.size());
        r.at2 += static_cast<int>(A2.tags.size());
        r.zt_false += static_cast<int>(z.falses.size());
        r.at1_false += static_cast<int>(A1.falses.size());
        r.at2_false += static_cast<int>(A2.falses.size());
        for (const Tag& t : A1.tags)
            if (!zt::sets::contains(z.tags, t)) {
                r.at1_only++;
                if (list && !r.refused)
                    print_tag("missed (apriltag d1 found)", f.name, t);
            }
        for (const Tag& t : z.tags)
            if (!zt::sets::contains(A1.tags, t)) {
                r.zt_only++;
                if (list)
                    print_tag("zynqtag only", f.name, t);
            }
        if (list) {
            for (const Tag& t : z.falses)
                print_tag("zynqtag false", f.name, t);
            for (const Tag& t : A1.falses)
                print_tag("apriltag d1 false", f.name, t);
        }
    }
    if (rounds <= 0)
        return r;
    // Each call runs the whole set once; the time per frame is its share.
    std::vector<zt::bench::Candidate> c;
    volatile std::size_t sink = 0;
    if (!r.refused)
        c.push_back({"zynqtag", [&] {
                         for (const auto& f : set.frames)
                             sink = sink + det.detect(f.image.view()).size();
                     }});
    c.push_back({"apriltag d1", [&] {
                     for (const auto& f : set.frames) {
                         zarray_t* d = a1.run(f.image);
                         sink = sink + static_cast<std::size_t>(zarray_size(d));
                         apriltag_detections_destroy(d);
                     }
                 }});
    c.push_back({"apriltag d2", [&] {
                     for (const auto& f : set.frames) {
                         zarray_t* d = a2.run(f.image);
                         sink = sink + static_cast<std::size_t>(zarray_size(d));
                         apriltag_detections_destroy(d);
                     }
                 }});
    const auto t = zt::bench::compare(c, rounds);
    const double n = std::max(1, r.frames);
    std::size_t i = 0;
    if (!r.refused) {
        r.zt_ms = t[i].min_ms / n;
        r.zt_med = t[i++].median_ms / n;
    }
    r.at1_ms = t[i].min_ms / n;
    r.at1_med = t[i++].median_ms / n;
    r.at2_ms = t[i].min_ms / n;
    r.at2_med = t[i].median_ms / n;
    return r;
}

std::string ms(double v) {
    if (v < 0)
        return "-";
    char b[32];
    std::snprintf(b, sizeof b, v < 10 ? "%.2f" : "%.1f", v);
    return b;
}

struct RealOptions {
    std::string real_dir = zt::sets::default_real_dir(), family = "tag36h11", ids;
    std::vector<std::string> names;
    bool list = false, no_timing = false;
} g_opt;

void options(CLI::App& app) {
    app.add_option("SET", g_opt.names,
                   "sets (default: all). real: 2024 2023 tag16h5-1280 tag36h11-640 robots corner "
                   "stress (from --real-dir); rendered: render-small-jpeg render-blur "
                   "render-contrast render-occluded render-large render-hd; or PATH, an image "
                   "file or a folder of images (with --family, --ids)");
    app.add_option("--real-dir", g_opt.real_dir, "the real frames")->type_name("DIR");
    app.add_option("--family", g_opt.family, "family of PATH sets")->type_name("NAME");
    app.add_option("--ids", g_opt.ids,
                   "valid ids of PATH sets, e.g. 1-16 or 0-6,24-30 (default: any)")
        ->type_name("LIST");
    app.add_flag("--list", g_opt.list,
                 "print every tag found by one and not the other, and false ones");
    app.add_flag("--no-timing", g_opt.no_timing, "counts only");
    app.footer(
        "\nzynqtag against apriltag 3 at quad_decimate 1 and 2 (one thread, the same frames, "
        "interleaved rounds; time per frame = minimum of the rounds, 5 rounds by default). "
        "Targets per set: zynqtag finds every tag apriltag 3 at decimate 1 finds, makes no false "
        "detection, and takes no more time than apriltag 3 at decimate 2.\n");
}

int run_real(const zt::bench::Args& args) {
    const std::string real_dir = g_opt.real_dir, family = g_opt.family, ids = g_opt.ids;
    std::vector<std::string> names = g_opt.names;
    const bool list = g_opt.list, no_timing = g_opt.no_timing;
    const std::vector<std::string> real = zt::sets::real_set_names(),
                                   rendered = zt::sets::rendered_set_names();
    if (names.empty()) {
        names = real;
        names.insert(names.end(), rendered.begin(), rendered.end());
    }
    const int rounds = no_timing ? 0 : args.rounds > 0 ? args.rounds : 5;
    std::vector<SetResult> results;
    zt::tools::Progress progress("zynqtag-bench real");
    for (const std::string& n : names) {
        const bool builtin = std::find(real.begin(), real.end(), n) != real.end() ||
                             std::find(rendered.begin(), rendered.end(), n) != rendered.end();
        const ImageSet set =
            builtin ? zt::sets::load_set(n, real_dir) : zt::sets::load_files(n, family, ids);
        results.push_back(measure(set, rounds, list));
        progress.update(static_cast<long>(results.size()), static_cast<long>(names.size()));
    }

    progress.done();
    zt::bench::Report rep("real");
    rep.info("threads", "1 (zynqtag threads=1, apriltag 3 nthreads=1, its defaults otherwise)");
    rep.info("rounds", rounds);
    rep.info("time per frame", "minimum of the rounds");
    rep.info("match", "same id, centres closer than a quarter side (>= 3 px)");
    if (!args.json) {
        std::printf(
            "| set | frames | zynqtag finds | apriltag 3 d1 | apriltag 3 d2 | "
            "d1 finds, zynqtag misses | zynqtag finds, d1 misses | false: zynqtag / d1 / "
            "d2 | ms: zynqtag | d1 | d2 | zynqtag / d2 |\n");
        std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    }
    for (const SetResult& r : results) {
        const bool has_t = r.zt_ms >= 0 && r.at2_ms > 0;
        if (!args.json) {
            char truth[32] = "";
            if (r.truth)
                std::snprintf(truth, sizeof truth, " (of %d)", r.truth);
            std::printf(
                "| %s | %d | %s%d%s | %d%s | %d | %d | %d | %d / %d / %d | %s | %s | %s | "
                "%s |\n",
                r.name.c_str(), r.frames, r.refused ? "refused, " : "", r.zt, truth, r.at1, "",
                r.at2, r.at1_only, r.zt_only, r.zt_false, r.at1_false, r.at2_false,
                ms(r.zt_ms).c_str(), ms(r.at1_ms).c_str(), ms(r.at2_ms).c_str(),
                has_t ? ms(r.zt_ms / r.at2_ms).c_str() : "-");
        }
        std::vector<std::pair<std::string, double>> cols = {
            {"frames", r.frames},        {"truth", r.truth},
            {"zynqtag", r.zt},           {"apriltag_d1", r.at1},
            {"apriltag_d2", r.at2},      {"d1_only", r.at1_only},
            {"zynqtag_only", r.zt_only}, {"zynqtag_false", r.zt_false},
            {"d1_false", r.at1_false},   {"d2_false", r.at2_false}};
        if (r.zt_ms >= 0) {
            cols.emplace_back("zynqtag_ms", r.zt_ms);
            cols.emplace_back("zynqtag_median_ms", r.zt_med);
        }
        if (r.at1_ms >= 0) {
            cols.emplace_back("d1_ms", r.at1_ms);
            cols.emplace_back("d1_median_ms", r.at1_med);
            cols.emplace_back("d2_ms", r.at2_ms);
            cols.emplace_back("d2_median_ms", r.at2_med);
        }
        if (args.json)
            rep.row(r.name, cols);
        if (r.refused)
            rep.info(r.name + ": zynqtag refused", r.refusal);
        if (has_t) {
            rep.ratio(r.name + ": zynqtag / apriltag d1 (time)", r.zt_ms / r.at1_ms);
            rep.ratio(r.name + ": zynqtag / apriltag d2 (time)", r.zt_ms / r.at2_ms);
        }
        rep.target(r.name + ": finds every tag apriltag 3 d1 finds", !r.refused && r.at1_only == 0);
        rep.target(r.name + ": no false detection", !r.refused && r.zt_false == 0);
        if (rounds > 0)
            rep.target(r.name + ": time <= apriltag 3 d2", has_t && r.zt_ms <= r.at2_ms);
    }
    if (!args.json)
        std::printf("\n");
    rep.print(args.json);
    return rep.all_targets_met() ? 0 : 1;
}

int run(const zt::bench::Args& args) {
    try {
        return run_real(args);
    } catch (const zt::InvalidArgument& e) {
        std::fprintf(stderr, "zynqtag-bench real: %s\n", e.what());
        return 2;
    }
}

}  // namespace

ZT_BENCH_MODE_OPTIONS("real", "detection on real and degraded frames: zynqtag vs apriltag 3 d1, d2",
                      run, options);
