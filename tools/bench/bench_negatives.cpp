// zynqtag-bench negatives: the false-accept rate per family on real photos
// and textures that hold no tag (tools/render/image_sets.hpp, fetched from
// Debian packages by tests/detect/fetch_negatives.sh). Every detection there
// is false. For each of libapriltag's families: the quads zynqtag decoded,
// its false detections (per frame and per 1000 decoded quads), the largest
// decision margin among them (a min_margin above it gives none on this set),
// and libapriltag's false detections at quad_decimate 1 with its defaults.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>
#include <zynqtag/family.hpp>

#include "apriltag_ref.hpp"
#include "bench.hpp"
#include "cli.hpp"
#include "image_sets.hpp"

namespace {

// The mode's options (bound by options(), read by run_negatives()).
std::string g_dir;
std::vector<std::string> g_fams;
double g_min_margin = zt::DetectorParams{}.min_margin;
double g_max_false_accept = zt::DetectorParams{}.max_false_accept;
int g_max_hamming = zt::DetectorParams{}.max_hamming;
bool g_list = false, g_no_apriltag = false;

void options(CLI::App& app) {
    g_dir = zt::sets::default_negatives_dir();
    app.add_option("FAMILY", g_fams, "families to run (default: every family)")
        ->check(zt::tools::one_of(zt::family_names()));
    app.add_option("--dir", g_dir, "the negative set (made by tests/detect/fetch_negatives.sh DIR)")
        ->type_name("DIR");
    app.add_option("--min-margin", g_min_margin, "zynqtag's min_margin")
        ->type_name("M")
        ->check(zt::tools::range(0, 1e6));
    app.add_option("--max-false-accept", g_max_false_accept, "zynqtag's max_false_accept")
        ->type_name("P")
        ->check(zt::tools::range(0, 1));
    app.add_option("--max-hamming", g_max_hamming, "zynqtag's max_hamming")
        ->type_name("N")
        ->check(zt::tools::range(0, 3, true));
    app.add_flag("--no-apriltag", g_no_apriltag, "zynqtag only");
    app.add_flag("--list", g_list, "print every false detection");
    app.footer("\nExit status: 0 if zynqtag makes no false detection, 1 if it does, 2 usage.\n");
}

int run(const zt::bench::Args& args) {
    const std::string& dir = g_dir;
    std::vector<std::string> fams = g_fams;
    zt::DetectorParams p;
    p.min_margin = g_min_margin;
    p.max_false_accept = g_max_false_accept;
    p.max_hamming = g_max_hamming;
    const bool list = g_list, with_at = !g_no_apriltag;
    if (fams.empty())
        fams = zt::family_names();
    const zt::sets::ImageSet set = zt::sets::load_negatives(dir);
    double mpix = 0;
    for (const auto& f : set.frames)
        mpix += f.image.width() * static_cast<double>(f.image.height()) / 1e6;

    zt::bench::Report rep("negatives");
    rep.info("set", set.what + " (" + dir + ")");
    rep.info("megapixels", std::round(mpix * 10) / 10);
    using zt::tools::format_number;
    rep.info("zynqtag", "min_margin " + format_number(p.min_margin) + ", max_false_accept " +
                            format_number(p.max_false_accept) + ", max_hamming " +
                            std::to_string(p.max_hamming));
    rep.info("apriltag 3",
             with_at ? "quad_decimate 1, 2 corrected bits (1 for > 4000 codes)" : "not run");
    if (!args.json)
        std::printf(
            "| family | quads decoded | zynqtag false | per 1000 quads | largest false "
            "margin | apriltag 3 false |\n|---|---|---|---|---|---|\n");
    int total = 0;
    for (const std::string& fam : fams) {
        zt::Detector det({fam}, p);
        long quads = 0;
        int falses = 0, at_falses = 0;
        double max_margin = -1;
        for (const auto& f : set.frames) {
            const auto& d = det.detect(f.image.view());
            quads += det.stats().quads;
            for (const zt::Detection& x : d) {
                ++falses;
                max_margin = std::max(max_margin, static_cast<double>(x.margin));
                if (list)
                    std::printf("    %-16s %-48s id %5d hamming %d margin %.1f at (%.0f, %.0f)\n",
                                fam.c_str(), f.name.c_str(), x.id, x.hamming, x.margin, x.center[0],
                                x.center[1]);
            }
            if (with_at)
                at_falses += static_cast<int>(zt::testing::apriltag_detect(f.image, fam).size());
        }
        total += falses;
        const double per_k = quads ? 1000.0 * falses / quads : 0;
        if (!args.json) {
            char m[32] = "-";
            if (falses)
                std::snprintf(m, sizeof m, "%.1f", max_margin);
            char at[32] = "-";
            if (with_at)
                std::snprintf(at, sizeof at, "%d", at_falses);
            std::printf("| %s | %ld | %d | %.3f | %s | %s |\n", fam.c_str(), quads, falses, per_k,
                        m, at);
        }
        std::vector<std::pair<std::string, double>> cols = {
            {"frames", static_cast<double>(set.frames.size())},
            {"quads", static_cast<double>(quads)},
            {"zynqtag_false", falses},
            {"zynqtag_false_per_1000_quads", per_k}};
        if (falses)
            cols.emplace_back("largest_false_margin", max_margin);
        if (with_at)
            cols.emplace_back("apriltag_false", at_falses);
        if (args.json)
            rep.row(fam, cols);
        rep.target(fam + ": no false detection", falses == 0);
    }
    if (!args.json)
        std::printf("\n");
    rep.print(args.json);
    return total == 0 ? 0 : 1;
}

}  // namespace

ZT_BENCH_MODE_OPTIONS("negatives", "false detections per family on photos and textures with no tag",
                      run, options);
