// Detection rates on scenes from zynqtag-render's library (zt_render), the
// project's renderer with exact ground truth, against libapriltag on the same
// images: every family, tags 15 to 160 px, tilts up to 60 degrees, several
// tags per scene, clean / noisy / blurred. Prints the rate table of
// docs/detector.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <zynqtag/detector.hpp>

#include "apriltag_ref.hpp"
#include "render.hpp"

namespace {

std::array<double, 9> mul(const std::array<double, 9>& a, const std::array<double, 9>& b) {
    std::array<double, 9> r{};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++)
                r[3 * i + j] += a[3 * i + k] * b[3 * k + j];
    return r;
}

double side_min(const std::array<std::array<double, 2>, 4>& c) {
    double m = 1e9;
    for (int k = 0; k < 4; k++)
        m = std::min(m, std::hypot(c[k][0] - c[(k + 1) % 4][0], c[k][1] - c[(k + 1) % 4][1]));
    return m;
}

struct Tally {
    int tags = 0, found = 0, found_at = 0, wrong = 0, wrong_at = 0;
    int at_only = 0;  // tags libapriltag finds and zynqtag misses (any size)
    double err_sum = 0, err_max = 0, err_at_sum = 0, err_at_max = 0;
    int err_n = 0, err_at_n = 0;
};

double corner_err(const double (*a)[2], const std::array<std::array<double, 2>, 4>& b) {
    double e = 0;
    for (int k = 0; k < 4; k++)
        e = std::max(e, std::hypot(a[k][0] - b[k][0], a[k][1] - b[k][1]));
    return e;
}

}  // namespace

TEST(DetectRates, RenderedScenesAgainstLibapriltag) {
    const std::vector<std::string> fams = zt::render::family_names();
    const char* kinds[3] = {"clean", "noise 4", "blur 0.8 + noise 2"};
    Tally tally[3];
    std::mt19937 rng(2026);
    std::uniform_real_distribution<double> U(0, 1);
    const zt::CameraModel cam = zt::CameraModel::from_vertical_fov(640, 480, 60);
    int scene_no = 0;
    for (const std::string& fam : fams) {
        zt::DetectorParams p;
        if (fam == "tag16h5")
            p.max_hamming = 0;  // see docs/detector.md
        zt::Detector det({fam}, p);
        const int ncodes = zt::render::family_info(fam).ncodes;
        for (int kind = 0; kind < 3; kind++) {
            for (int rep = 0; rep < 2; rep++) {
                zt::render::Scene s;
                s.camera = cam;
                s.supersample = 6;
                s.seed = static_cast<uint32_t>(++scene_no);
                s.background = 90 + 80 * U(rng);
                if (kind == 1)
                    s.noise_sigma = 4;
                if (kind == 2) {
                    s.blur_sigma = 0.8;
                    s.noise_sigma = 2;
                }
                // three tags side by side: sizes 15..160 px (log-uniform), tilt <= 60 deg
                for (int t = 0; t < 3; t++) {
                    zt::render::TagSpec tag;
                    tag.family = fam;
                    tag.id = static_cast<int>(U(rng) * ncodes) % ncodes;
                    tag.size = 0.1;
                    tag.margin = 1;
                    const double side = 15 * std::pow(160.0 / 15, U(rng));
                    const double z = cam.fy * tag.size / side;
                    const double tilt = (U(rng) < 0.3 ? 0 : U(rng)) * 60 * M_PI / 180,
                                 axis = U(rng) * 2 * M_PI;
                    const double spin = U(rng) * 2 * M_PI;
                    tag.pose.R = mul(zt::render::rotation_from_rvec(tilt * std::cos(axis),
                                                                    tilt * std::sin(axis), 0),
                                     zt::render::rotation_from_rvec(0, 0, spin));
                    const double u = 110 + 210 * t + (U(rng) - 0.5) * 40,
                                 v = 240 + (U(rng) - 0.5) * 200;
                    tag.pose.t = {(u - cam.cx) * z / cam.fx, (v - cam.cy) * z / cam.fy, z};
                    s.tags.push_back(tag);
                }
                const zt::render::Rendered r = zt::render::render(s);
                const auto& d = det.detect(r.image.view());
                const auto at = zt::testing::apriltag_detect(r.image, fam);
                Tally& ty = tally[kind];
                // detections not of a rendered tag (any tag: also those
                // partly outside the image)
                auto of_a_tag = [&](int id, const double* c) {
                    for (const auto& tr : r.truth)
                        if (tr.id == id && std::hypot(c[0] - tr.center[0], c[1] - tr.center[1]) < 5)
                            return true;
                    return false;
                };
                int matched = 0, matched_at = 0;
                for (const auto& x : d)
                    matched += of_a_tag(x.id, x.center);
                for (const auto& a : at)
                    matched_at += of_a_tag(a.id, a.center.data());
                for (const auto& truth : r.truth) {
                    if (!truth.in_image || !truth.facing)
                        continue;
                    const bool required = side_min(truth.corners) >= 15;
                    const zt::Detection* hit = nullptr;
                    for (const auto& x : d)
                        if (x.id == truth.id && std::hypot(x.center[0] - truth.center[0],
                                                           x.center[1] - truth.center[1]) < 5)
                            hit = &x;
                    const zt::testing::RefDetection* ah = nullptr;
                    for (const auto& a : at)
                        if (a.id == truth.id && std::hypot(a.center[0] - truth.center[0],
                                                           a.center[1] - truth.center[1]) < 5)
                            ah = &a;
                    if (ah && !hit) {
                        ty.at_only++;
                        std::printf(
                            "  libapriltag finds, zynqtag misses: %s id %d, %s, min side "
                            "%.1f px, at (%.1f, %.1f)\n",
                            fam.c_str(), truth.id, kinds[kind], side_min(truth.corners),
                            truth.center[0], truth.center[1]);
                    }
                    if (!required)
                        continue;
                    ty.tags++;
                    if (hit) {
                        ty.found++;
                        const double e = corner_err(hit->corners, truth.corners);
                        if (e > 0.5 && std::getenv("ZT_TEST_DUMP"))
                            zt::render::write_image(
                                std::string(std::getenv("ZT_TEST_DUMP")) + "/large-" + fam + ".png",
                                r.image);
                        if (e > 0.5)
                            std::printf(
                                "  large corner error %.2f px: %s id %d (%s), min side %.1f, at "
                                "(%.1f, %.1f)\n",
                                e, fam.c_str(), truth.id, kinds[kind], side_min(truth.corners),
                                truth.center[0], truth.center[1]);
                        if (e > 0.5)
                            for (int k = 0; k < 4; k++)
                                std::printf(
                                    "    corner %d: zynqtag (%.2f, %.2f) truth (%.2f, %.2f)\n", k,
                                    hit->corners[k][0], hit->corners[k][1], truth.corners[k][0],
                                    truth.corners[k][1]);
                        ty.err_sum += e;
                        ty.err_max = std::max(ty.err_max, e);
                        ty.err_n++;
                    } else {
                        if (std::getenv("ZT_TEST_DUMP"))
                            zt::render::write_image(std::string(std::getenv("ZT_TEST_DUMP")) +
                                                        "/miss-" + fam + "-" +
                                                        std::to_string(truth.id) + ".png",
                                                    r.image);
                        std::printf("  missed: %s id %d, %s, min side %.1f px (apriltag 3: %s)\n",
                                    fam.c_str(), truth.id, kinds[kind], side_min(truth.corners),
                                    ah ? "found" : "missed too");
                    }
                    if (ah) {
                        ty.found_at++;
                        double c[4][2];
                        for (int k = 0; k < 4; k++)
                            c[k][0] = ah->corners[k][0], c[k][1] = ah->corners[k][1];
                        const double e = corner_err(c, truth.corners);
                        ty.err_at_sum += e;
                        ty.err_at_max = std::max(ty.err_at_max, e);
                        ty.err_at_n++;
                    }
                }
                if (static_cast<int>(d.size()) != matched)
                    for (const auto& x : d)
                        std::printf(
                            "  zynqtag detection %s id %d hamming %d margin %.1f at (%.1f, %.1f) "
                            "(%s)\n",
                            x.family, x.id, x.hamming, x.margin, x.center[0], x.center[1],
                            kinds[kind]);
                if (static_cast<int>(d.size()) != matched)
                    for (const auto& tr : r.truth)
                        std::printf("    truth id %d at (%.1f, %.1f) in_image %d facing %d\n",
                                    tr.id, tr.center[0], tr.center[1], tr.in_image, tr.facing);
                ty.wrong += static_cast<int>(d.size()) - matched;
                ty.wrong_at += static_cast<int>(at.size()) - matched_at;
            }
        }
    }
    std::printf(
        "\n| scenes (%zu families x 2, 3 tags each) | tags >= 15 px | zynqtag found | apriltag 3 "
        "found | "
        "zynqtag corner err mean / max | apriltag 3 corner err mean / max | false/wrong zynqtag | "
        "apriltag 3 | libapriltag finds, zynqtag misses |\n",
        fams.size());
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    for (int k = 0; k < 3; k++) {
        const Tally& t = tally[k];
        std::printf(
            "| %s | %d | %d (%.1f %%) | %d (%.1f %%) | %.3f / %.3f px | %.3f / %.3f px | %d | %d "
            "| %d |\n",
            kinds[k], t.tags, t.found, 100.0 * t.found / t.tags, t.found_at,
            100.0 * t.found_at / t.tags, t.err_sum / std::max(1, t.err_n), t.err_max,
            t.err_at_sum / std::max(1, t.err_at_n), t.err_at_max, t.wrong, t.wrong_at, t.at_only);
    }
    // clean renders: every tag; with noise or blur: every tag libapriltag finds
    // (matched to the rendered tag by id and position), whatever its size
    EXPECT_EQ(tally[0].found, tally[0].tags);
    for (int k = 0; k < 3; k++) {
        EXPECT_EQ(tally[k].at_only, 0) << kinds[k] << ": tags libapriltag finds, zynqtag misses";
        EXPECT_GT(tally[k].found_at, tally[k].tags / 2) << kinds[k] << ": libapriltag found few";
        EXPECT_GE(tally[k].found, tally[k].tags * 9 / 10) << kinds[k];
        EXPECT_EQ(tally[k].wrong, 0) << kinds[k];
    }
    EXPECT_LT(tally[0].err_sum / tally[0].err_n, 0.1);
}
