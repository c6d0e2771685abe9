// zynqtag-bench negatives: the false-accept rate per family on real photos
// and textures that hold no tag (tools/render/image_sets.hpp, fetched from
// Debian packages by tests/detect/fetch_negatives.sh). Every detection there
// is false. For each of libapriltag's families: the quads zynqtag decoded,
// its false detections (per frame and per 1000 decoded quads), the largest
// decision margin among them (a min_margin above it gives none on this set),
// and libapriltag's false detections at quad_decimate 1 with its defaults.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>
#include <zynqtag/family.hpp>

#include "apriltag_ref.hpp"
#include "bench.hpp"
#include "image_sets.hpp"

namespace {

const char* kHelp =
    "usage: zynqtag-bench negatives [options] [FAMILY...]\n"
    "False detections of zynqtag and apriltag 3 (quad_decimate 1, its defaults) per\n"
    "family on photos and textures with no tag (default: every family).\n"
    "Options:\n"
    "  --dir DIR              the negative set (default: the build's negatives/, made by\n"
    "                         tests/detect/fetch_negatives.sh DIR)\n"
    "  --min-margin M         zynqtag's min_margin (default: the detector's)\n"
    "  --max-false-accept P   zynqtag's max_false_accept (default: the detector's)\n"
    "  --max-hamming N        zynqtag's max_hamming (default: the detector's)\n"
    "  --no-apriltag          zynqtag only\n"
    "  --list                 print every false detection\n"
    "  --json                 one JSON object instead of the table\n"
    "Exit status: 0 if zynqtag makes no false detection, 1 if it does, 2 for bad arguments.\n";

double number(const std::string& opt, const std::string& v) {
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end)
        throw zt::InvalidArgument(opt + " '" + v + "': not a number");
    return x;
}

int run_negatives(const zt::bench::Args& args) {
    std::string dir = zt::sets::default_negatives_dir();
    std::vector<std::string> fams;
    zt::DetectorParams p;
    bool list = false, with_at = true;
    for (std::size_t i = 0; i < args.rest.size(); ++i) {
        const std::string& a = args.rest[i];
        auto val = [&]() -> std::string {
            if (i + 1 >= args.rest.size())
                throw zt::InvalidArgument(a + " needs a value");
            return args.rest[++i];
        };
        if (a == "-h" || a == "--help") {
            std::fputs(kHelp, stdout);
            return 0;
        } else if (a == "--dir") {
            dir = val();
        } else if (a == "--min-margin") {
            p.min_margin = number(a, val());
        } else if (a == "--max-false-accept") {
            p.max_false_accept = number(a, val());
        } else if (a == "--max-hamming") {
            p.max_hamming = static_cast<int>(number(a, val()));
        } else if (a == "--no-apriltag") {
            with_at = false;
        } else if (a == "--list") {
            list = true;
        } else if (!a.empty() && a[0] == '-') {
            throw zt::InvalidArgument("unknown option '" + a + "' (see --help)");
        } else {
            zt::apriltag_family_of(a);  // throws for an unknown family
            fams.push_back(a);
        }
    }
    if (fams.empty())
        fams = zt::family_names();
    const zt::sets::ImageSet set = zt::sets::load_negatives(dir);
    double mpix = 0;
    for (const auto& f : set.frames)
        mpix += f.image.width() * static_cast<double>(f.image.height()) / 1e6;

    zt::bench::Report rep("negatives");
    rep.info("set", set.what + " (" + dir + ")");
    char b[64];
    std::snprintf(b, sizeof b, "%.1f", mpix);
    rep.info("megapixels", b);
    std::snprintf(b, sizeof b, "min_margin %.1f, max_false_accept %g, max_hamming %d", p.min_margin,
                  p.max_false_accept, p.max_hamming);
    rep.info("zynqtag", b);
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

int run(const zt::bench::Args& args) {
    try {
        return run_negatives(args);
    } catch (const zt::InvalidArgument& e) {
        std::fprintf(stderr, "zynqtag-bench negatives: %s\n", e.what());
        return 2;
    }
}

}  // namespace

ZT_BENCH_MODE("negatives", "false detections per family on photos and textures with no tag", run);
