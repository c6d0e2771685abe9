// Detection on rendered scenes: ids, corners against ground truth, agreement
// with libapriltag, false positives, threads, bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <utility>
#include <vector>

#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>

#include "scene.hpp"

extern "C" {
#include <apriltag.h>
}

using zt_test::Corners;
using zt_test::TagPlacement;

namespace {

zt::GrayView view(const cv::Mat& m) {
    return {m.data, m.cols, m.rows, static_cast<std::ptrdiff_t>(m.step)};
}

struct AtDet {
    int id;
    double c[4][2];
    double margin;
};

// libapriltag's detector, one per family and decimation, kept for the run
// (its 2-bit decode tables for the large families take seconds to build; for
// those with over 10000 codes it corrects 1 bit, as its documentation advises)
// and destroyed at exit.
apriltag_detector_t* apriltag_for(const std::string& fam_name, float decimate) {
    struct Entry {
        std::string fam;
        float decimate;
        std::unique_ptr<apriltag_detector_t, void (*)(apriltag_detector_t*)> td;
    };
    static std::vector<Entry> cache;
    for (const Entry& e : cache)
        if (e.fam == fam_name && e.decimate == decimate)
            return e.td.get();
    apriltag_family_t* fam = zt_test::family(fam_name);
    Entry e{fam_name, decimate, {apriltag_detector_create(), apriltag_detector_destroy}};
    apriltag_detector_add_family_bits(e.td.get(), fam, fam->ncodes > 10000 ? 1 : 2);
    e.td->quad_decimate = decimate;
    e.td->nthreads = 1;
    cache.push_back(std::move(e));
    return cache.back().td.get();
}

std::vector<AtDet> apriltag_detect(const std::string& fam_name, const cv::Mat& img,
                                   float decimate = 1) {
    apriltag_detector_t* td = apriltag_for(fam_name, decimate);
    image_u8_t im = {img.cols, img.rows, static_cast<int32_t>(img.step), img.data};
    zarray_t* dets = apriltag_detector_detect(td, &im);
    std::vector<AtDet> out;
    for (int i = 0; i < zarray_size(dets); i++) {
        apriltag_detection_t* d;
        zarray_get(dets, i, &d);
        AtDet a;
        a.id = d->id;
        a.margin = d->decision_margin;
        for (int k = 0; k < 4; k++) {
            a.c[k][0] = d->p[k][0];
            a.c[k][1] = d->p[k][1];
        }
        out.push_back(a);
    }
    apriltag_detections_destroy(dets);
    return out;
}

double corner_err(const double a[4][2], const Corners& b) {
    double e = 0;
    for (int k = 0; k < 4; k++)
        e = std::max(e, std::hypot(a[k][0] - b[k][0], a[k][1] - b[k][1]));
    return e;
}

[[maybe_unused]] const zt::Detection* find(const std::vector<zt::Detection>& d,
                                           const std::string& fam, int id) {
    for (const zt::Detection& x : d)
        if (fam == x.family && x.id == id)
            return &x;
    return nullptr;
}

}  // namespace

TEST(Detect, SingleTagCornersAndApriltagAgreement) {
    zt_test::SceneOptions o;
    TagPlacement t;
    t.id = 7;
    t.corners = zt_test::place(320.3, 240.7, 120, 0.3);
    const cv::Mat img = zt_test::render({t}, o);
    zt::Detector det({"tag36h11"});
    const auto& d = det.detect(view(img));
    ASSERT_EQ(d.size(), 1u);
    EXPECT_EQ(d[0].id, 7);
    EXPECT_EQ(d[0].hamming, 0);
    const double err = corner_err(d[0].corners, t.corners);
    std::printf("zynqtag corner error %.4f px\n", err);
    EXPECT_LT(err, 0.1);
    const auto at = apriltag_detect("tag36h11", img);
    ASSERT_EQ(at.size(), 1u);
    EXPECT_EQ(at[0].id, 7);
    Corners atc;
    for (int k = 0; k < 4; k++)
        atc[k] = {at[0].c[k][0], at[0].c[k][1]};
    const double err_at = corner_err(at[0].c, t.corners);
    std::printf("apriltag corner error %.4f px, zynqtag vs apriltag %.4f px\n", err_at,
                corner_err(d[0].corners, atc));
    EXPECT_LT(corner_err(d[0].corners, atc), 0.5);
}

namespace {

struct SweepResult {
    int scenes = 0, found = 0, found_at = 0, wrong = 0;
    int both = 0, at_only = 0;  // found by both; by libapriltag and not zynqtag
    double max_err = 0, max_err_at = 0, max_vs_at = 0;
};

// One tag per scene; reports both detectors' rates and errors.
SweepResult sweep(const std::string& fam, const std::vector<double>& sides,
                  const std::vector<double>& rots, const std::vector<double>& tilts,
                  const zt_test::SceneOptions& base, bool verbose) {
    SweepResult r;
    zt::Detector det({fam});
    const int ncodes = static_cast<int>(zt_test::family(fam)->ncodes);
    int n = 0;
    for (double side : sides)
        for (double rot : rots)
            for (double tilt : tilts) {
                zt_test::SceneOptions o = base;
                o.seed = static_cast<unsigned>(++n);
                TagPlacement t;
                t.family = fam;
                t.id = (n * 37) % ncodes;
                t.corners =
                    zt_test::place(320 + 0.37 * n, 240 - 0.21 * n, side, rot, tilt, 0.4 * n);
                const cv::Mat img = zt_test::render({t}, o);
                const auto& d = det.detect(view(img));
                r.scenes++;
                const zt::Detection* hit = find(d, fam, t.id);
                r.wrong += static_cast<int>(d.size()) - (hit ? 1 : 0);
                const auto at = apriltag_detect(fam, img);
                const AtDet* ah = nullptr;
                for (const AtDet& a : at)
                    if (a.id == t.id)
                        ah = &a;
                if (ah) {
                    r.found_at++;
                    r.max_err_at = std::max(r.max_err_at, corner_err(ah->c, t.corners));
                }
                if (ah && !hit)
                    r.at_only++;
                if (hit) {
                    r.found++;
                    r.max_err = std::max(r.max_err, corner_err(hit->corners, t.corners));
                    if (ah) {
                        r.both++;
                        Corners ac;
                        for (int k = 0; k < 4; k++)
                            ac[k] = {ah->c[k][0], ah->c[k][1]};
                        r.max_vs_at = std::max(r.max_vs_at, corner_err(hit->corners, ac));
                    }
                }
                if (!hit && std::getenv("ZT_TEST_DUMP"))  // pictures of misses, for looking at
                    cv::imwrite(std::string(std::getenv("ZT_TEST_DUMP")) + "/miss-" + fam + "-" +
                                    std::to_string(n) + ".png",
                                img);
                if (verbose && (!hit || d.size() != 1))
                    std::printf(
                        "  %s id %d side %.0f rot %.2f tilt %.2f: zynqtag %s (%zu dets), apriltag "
                        "%s\n",
                        fam.c_str(), t.id, side, rot, tilt, hit ? "found" : "MISSED", d.size(),
                        ah ? "found" : "missed");
            }
    // agreement with libapriltag: every tag it finds, zynqtag finds, and their
    // corners agree on every tag both found (its own corners are off by up to
    // ~0.3 px on these renders; zynqtag's by under 0.1). The corner agreement
    // must rest on tags libapriltag really found: on clean renders of these
    // sizes it finds at least half of them.
    EXPECT_EQ(r.at_only, 0) << fam << ": tags libapriltag finds and zynqtag misses";
    EXPECT_GE(2 * r.both, r.scenes) << fam << ": libapriltag found too few tags to compare with";
    EXPECT_LT(r.max_vs_at, 0.5) << fam;
    std::printf(
        "%-18s scenes %3d  zynqtag found %3d (max corner err %.3f px)  apriltag found %3d (max err "
        "%.3f px)  "
        "max |zynqtag - apriltag| %.3f px  wrong %d  apriltag only %d\n",
        fam.c_str(), r.scenes, r.found, r.max_err, r.found_at, r.max_err_at, r.max_vs_at, r.wrong,
        r.at_only);
    return r;
}

}  // namespace

class Families : public ::testing::TestWithParam<std::string> {};

TEST_P(Families, CleanRendersAllFoundWithSubPixelCorners) {
    zt_test::SceneOptions o;
    const SweepResult r = sweep(GetParam(), {40, 90}, {0, 0.8, 2.0, 3.5}, {0, 0.6}, o, true);
    EXPECT_EQ(r.found, r.scenes);
    EXPECT_EQ(r.wrong, 0);
    EXPECT_LT(r.max_err, 0.1);
}

// Named after the family (tests/detect/CMakeLists.txt picks some by name).
INSTANTIATE_TEST_SUITE_P(All, Families,
                         ::testing::Values("tag36h11", "tag36h10", "tag25h9", "tag16h5",
                                           "tagCircle21h7", "tagCircle49h12", "tagStandard41h12",
                                           "tagStandard52h13", "tagCustom48h12"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

TEST(Detect, SmallTagsDownTo15Pixels) {
    zt_test::SceneOptions o;
    const SweepResult r =
        sweep("tag36h11", {15, 18, 22, 28}, {0, 0.4, 1.1, 2.6}, {0, 0.5}, o, true);
    EXPECT_EQ(r.found, r.scenes);
    EXPECT_EQ(r.wrong, 0);
}

TEST(Detect, PerspectiveUpTo60Degrees) {
    zt_test::SceneOptions o;
    const SweepResult r =
        sweep("tag36h11", {50, 100}, {0, 0.7, 1.9, 4.0}, {0.8, 0.95, 1.05}, o, true);
    EXPECT_EQ(r.found, r.scenes);
    EXPECT_EQ(r.wrong, 0);
    EXPECT_LT(r.max_err, 0.1);
}

TEST(Detect, NoiseAndBlur) {
    zt_test::SceneOptions o;
    o.noise_sigma = 8;
    o.background = -1;
    SweepResult r = sweep("tag36h11", {24, 40, 80}, {0, 0.9, 2.3}, {0, 0.7}, o, true);
    EXPECT_EQ(r.found, r.scenes);
    EXPECT_EQ(r.wrong, 0);
    o.noise_sigma = 3;
    o.blur_sigma = 1.2;
    r = sweep("tag36h11", {32, 48, 80}, {0, 0.9, 2.3}, {0, 0.7}, o, true);
    EXPECT_EQ(r.found, r.scenes);
    EXPECT_EQ(r.wrong, 0);
}

TEST(Detect, NoFalsePositivesOnTagFreeImages) {
    // every family at the defaults (2 corrected bits), except tag16h5: its
    // codes are only 5 bits apart, so correcting 2 finds tags in noise (as in
    // apriltag 3, whose documentation advises 0 for it); it runs with 0
    std::vector<std::string> fams;
    for (const std::string& f : zt::family_names())
        if (f != "tag16h5")
            fams.push_back(f);
    zt::Detector det(fams);
    zt::DetectorParams p16;
    p16.max_hamming = 0;
    zt::Detector det16({"tag16h5"}, p16);
    int total = 0, at_total = 0;
    for (unsigned seed = 1; seed <= 12; seed++) {
        zt_test::SceneOptions o;
        o.seed = seed;
        cv::Mat img;
        if (seed % 3 == 0) {
            img = cv::Mat(480, 640, CV_8UC1);
            cv::randu(img, 0, 256);  // white noise
        } else if (seed % 3 == 1) {
            o.background = -1;  // smooth texture with noise
            o.noise_sigma = 6;
            img = zt_test::render({}, o);
        } else {
            img = zt_test::render_clutter(o);  // squares, checkered squares, lines
        }
        const auto& d = det.detect(view(img));
        for (const zt::Detection& x : d)
            std::printf("  false positive on image %u: %s id %d hamming %d margin %.1f\n", seed,
                        x.family, x.id, x.hamming, x.margin);
        total += static_cast<int>(d.size());
        const auto& d16 = det16.detect(view(img));
        for (const zt::Detection& x : d16)
            std::printf("  false positive on image %u: %s id %d margin %.1f\n", seed, x.family,
                        x.id, x.margin);
        total += static_cast<int>(d16.size());
        at_total += static_cast<int>(apriltag_detect("tag36h11", img).size());
    }
    std::printf("tag-free images: zynqtag %d detections (all families), libapriltag tag36h11 %d\n",
                total, at_total);
    EXPECT_EQ(total, 0);
}

TEST(Detect, SeveralTagsAndFamiliesInOneScene) {
    zt_test::SceneOptions o;
    o.background = -1;
    std::vector<TagPlacement> tags;
    const char* fams[] = {"tag36h11",      "tag25h9",  "tagStandard41h12",
                          "tagCircle21h7", "tag36h11", "tag16h5"};
    for (int i = 0; i < 6; i++) {
        TagPlacement t;
        t.family = fams[i];
        t.id = 3 + i * 5;
        t.corners = zt_test::place(110 + (i % 3) * 210, 130 + (i / 3) * 220, 60 + 10 * i, 0.5 * i,
                                   0.3 * (i % 2), i);
        tags.push_back(t);
    }
    const cv::Mat img = zt_test::render(tags, o);
    zt::Detector det({"tag36h11", "tag25h9", "tagStandard41h12", "tagCircle21h7", "tag16h5"});
    const auto& d = det.detect(view(img));
    EXPECT_EQ(d.size(), tags.size());
    for (const TagPlacement& t : tags) {
        const zt::Detection* hit = find(d, t.family, t.id);
        ASSERT_NE(hit, nullptr) << t.family << " " << t.id;
        EXPECT_LT(corner_err(hit->corners, t.corners), 0.1) << t.family << " " << t.id;
    }
}

TEST(Detect, WorkerPoolGivesTheSameDetections) {
    zt_test::SceneOptions o;
    o.background = -1;
    o.noise_sigma = 4;
    std::vector<TagPlacement> tags;
    for (int i = 0; i < 8; i++) {
        TagPlacement t;
        t.id = 100 + i;
        t.corners =
            zt_test::place(80 + (i % 4) * 160, 120 + (i / 4) * 240, 30 + 12 * i, 0.7 * i, 0.4, i);
        tags.push_back(t);
    }
    const cv::Mat img = zt_test::render(tags, o);
    zt::Detector one({"tag36h11"});
    const std::vector<zt::Detection> ref = one.detect(view(img));
    EXPECT_EQ(ref.size(), tags.size());
    for (int threads : {2, 3, 4}) {
        zt::DetectorParams p;
        p.threads = threads;
        zt::Detector many({"tag36h11"}, p);
        for (int rep = 0; rep < 3; rep++) {
            const auto& d = many.detect(view(img));
            ASSERT_EQ(d.size(), ref.size()) << threads;
            for (size_t i = 0; i < d.size(); i++) {
                EXPECT_EQ(d[i].id, ref[i].id);
                EXPECT_EQ(d[i].hamming, ref[i].hamming);
                EXPECT_EQ(d[i].margin, ref[i].margin);
                for (int k = 0; k < 4; k++) {
                    EXPECT_EQ(d[i].corners[k][0], ref[i].corners[k][0]);
                    EXPECT_EQ(d[i].corners[k][1], ref[i].corners[k][1]);
                }
            }
        }
        EXPECT_EQ(many.stats().edges, one.stats().edges);
        EXPECT_EQ(many.stats().quads, one.stats().quads);
    }
}

// Union-find and the cluster gathering run on the pool in row stripes: the
// clusters themselves (the debug image numbers them in scan order) must be the
// one thread's, on scenes whose clusters cross the stripes' boundaries
// everywhere (tags, clutter, texture, noise), and on sizes with short stripes.
TEST(Detect, WorkerPoolGivesTheSameClusters) {
    struct Case {
        int w, h;
        bool clutter;
        double noise;
    };
    const Case cases[] = {{640, 480, false, 4},
                          {640, 480, true, 0},
                          {640, 480, true, 8},
                          {320, 40, true, 2},
                          {1024, 64, false, 0}};
    unsigned seed = 1;
    for (const Case& c : cases) {
        zt_test::SceneOptions o;
        o.width = c.w;
        o.height = c.h;
        o.background = -1;
        o.noise_sigma = c.noise;
        o.seed = seed++;
        cv::Mat img;
        if (c.clutter) {
            img = zt_test::render_clutter(o);
        } else {
            std::vector<TagPlacement> tags;
            for (int i = 0; i < 6; i++) {
                TagPlacement t;
                t.id = 7 + i;
                const double side = std::min(c.w, c.h) * 0.4;
                t.corners = zt_test::place(c.w * (i + 0.5) / 6, c.h / 2.0, side, 0.6 * i, 0.3, i);
                tags.push_back(t);
            }
            img = zt_test::render(tags, o);
        }
        zt::DetectorParams p1;
        p1.debug = true;
        zt::Detector one({"tag36h11"}, p1);
        one.detect(view(img));
        const zt::GrayView ref = one.debug_image("clusters");
        ASSERT_FALSE(ref.empty());
        const zt::DetectorStats s1 = one.stats();
        EXPECT_GT(s1.clusters, 0);
        for (int threads : {2, 3, 4, 8}) {
            zt::DetectorParams p = p1;
            p.threads = threads;
            zt::Detector many({"tag36h11"}, p);
            for (int rep = 0; rep < 2; rep++) {
                many.detect(view(img));
                const zt::DetectorStats& s = many.stats();
                EXPECT_EQ(s.clusters, s1.clusters) << c.w << "x" << c.h << " threads " << threads;
                EXPECT_EQ(s.segments, s1.segments) << c.w << "x" << c.h << " threads " << threads;
                EXPECT_EQ(s.quads, s1.quads) << c.w << "x" << c.h << " threads " << threads;
                const zt::GrayView d = many.debug_image("clusters");
                int differ = 0;
                for (int y = 0; y < ref.height; y++)
                    for (int x = 0; x < ref.width; x++)
                        differ += d.at(x, y) != ref.at(x, y);
                EXPECT_EQ(differ, 0) << c.w << "x" << c.h << " threads " << threads;
            }
        }
    }
}

TEST(Detect, PrecomputedPlanesGiveTheSameAsOwnPlanes) {
    zt_test::SceneOptions o;
    TagPlacement t;
    t.id = 42;
    t.corners = zt_test::place(200, 200, 70, 1.0, 0.5, 0.3);
    const cv::Mat img = zt_test::render({t}, o);
    zt::PlaneSet ps;
    ps.resize(img.cols, img.rows);
    zt::planes_reference(view(img), zt::blur_coefs_for_sigma(0.8), ps.out());
    zt::Detector a({"tag36h11"}), b({"tag36h11"});
    const std::vector<zt::Detection> da = a.detect(view(img));
    const auto& db = b.detect(view(img), ps.in());
    ASSERT_EQ(da.size(), 1u);
    ASSERT_EQ(db.size(), 1u);
    EXPECT_EQ(da[0].id, db[0].id);
    EXPECT_EQ(da[0].corners[0][0], db[0].corners[0][0]);
    // decoding from the blurred plane when there is no gray frame
    zt::PlanesIn only = ps.in();
    const auto& dc = b.detect(zt::GrayView{}, only);
    ASSERT_EQ(dc.size(), 1u);
    EXPECT_EQ(dc[0].id, 42);
}

TEST(Detect, BadInputIsAClearError) {
    EXPECT_THROW(zt::Detector({"tag99h1"}), zt::InvalidArgument);
    EXPECT_THROW(zt::Detector(std::vector<std::string>{}), zt::InvalidArgument);
    zt::DetectorParams p;
    p.max_hamming = 7;
    EXPECT_THROW(zt::Detector({"tag36h11"}, p), zt::InvalidArgument);
    p = {};
    p.threads = 0;
    EXPECT_THROW(zt::Detector({"tag36h11"}, p), zt::InvalidArgument);
    zt::Detector det({"tag36h11"});
    std::vector<uint8_t> small(8 * 8);
    EXPECT_THROW(det.detect(zt::GrayView{small.data(), 8, 8, 8}), zt::InvalidArgument);
    zt::PlaneSet ps;
    ps.resize(64, 64);
    zt::PlanesIn in = ps.in();
    in.theta = {};
    EXPECT_THROW(det.detect(zt::GrayView{}, in), zt::InvalidArgument);
    in = ps.in();
    in.blur = {};
    EXPECT_THROW(det.detect(zt::GrayView{}, in), zt::InvalidArgument);
    EXPECT_TRUE(det.debug_image("edges").empty());  // not in debug mode
}

// A frame larger than the FPGA core takes (3256x1228, 280 tags): the CPU path
// detects every tag, only the board's ids, and reports memory that follows
// the frame, not a worst-case reservation.
TEST(Detect, StressBoardBeyondTheCoreSize) {
    const std::string path = std::string(ZT_SHARED_DIR) + "/real/apriltag_36h11_stress_test.png";
    const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(img.empty()) << path;
    ASSERT_GT(img.cols, ZT_MAX_WIDTH);
    zt::Detector det({"tag36h11"});
    const auto& d = det.detect(
        zt::GrayView{img.data, img.cols, img.rows, static_cast<std::ptrdiff_t>(img.step)});
    int valid = 0;
    for (const zt::Detection& t : d)
        valid += t.id % 24 <= 6 && t.id <= 102;  // 0-6, 24-30, 48-54, 72-78, 96-102
    EXPECT_EQ(d.size(), 280u);
    EXPECT_EQ(valid, 280);
    const double per_pixel = static_cast<double>(det.stats().memory_bytes) / (img.cols * img.rows);
    EXPECT_LT(per_pixel, 64.0) << det.stats().memory_bytes << " bytes";
}

// Decimation (apriltag 3's quad_decimate): quads found on the frame shrunk
// twice, corners refined and tags decoded at full resolution. On the FRC field
// photos of ../shared/real it finds the tags full resolution finds, with the
// same ids and corners within a few hundredths of a pixel of them.
TEST(Detect, DecimateFindsTheSameTagsRefinedAtFullResolution) {
    zt::Detector full({"tag36h11"});
    zt::DetectorParams p;
    p.decimate = 2;
    zt::Detector dec({"tag36h11"}, p);
    int found = 0;
    double worst = 0;
    for (const char* name :
         {"2024_Amp_42in.jpg", "2024_GeneralField1.jpg", "2024_GeneralField3.jpg",
          "2024_SpeakerCenter_63in.jpg", "2024_StageLeft_51in.jpg"}) {
        const std::string path = std::string(ZT_SHARED_DIR) + "/real/" + name;
        const cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
        ASSERT_FALSE(img.empty()) << path;
        const zt::GrayView g{img.data, img.cols, img.rows, static_cast<std::ptrdiff_t>(img.step)};
        const std::vector<zt::Detection> a = full.detect(g);
        const std::vector<zt::Detection>& b = dec.detect(g);
        EXPECT_EQ(a.size(), b.size()) << name;
        for (const zt::Detection& da : a) {
            bool match = false;
            for (const zt::Detection& db : b) {
                if (db.id != da.id ||
                    std::hypot(db.center[0] - da.center[0], db.center[1] - da.center[1]) > 2)
                    continue;
                match = true;
                for (int k = 0; k < 4; k++)
                    worst = std::max(worst, std::hypot(db.corners[k][0] - da.corners[k][0],
                                                       db.corners[k][1] - da.corners[k][1]));
            }
            EXPECT_TRUE(match) << name << " id " << da.id;
            found += match;
        }
    }
    EXPECT_GE(found, 5);
    EXPECT_LT(worst, 0.1);
    // the segmentation ran on a quarter of the pixels
    EXPECT_LT(dec.stats().edges, full.stats().edges / 2);
    p.decimate = 5;
    EXPECT_THROW(zt::Detector({"tag36h11"}, p), zt::InvalidArgument);
}

TEST(Detect, DebugImagesShowEachStage) {
    zt::DetectorParams p;
    p.debug = true;
    zt::Detector det({"tag36h11"}, p);
    zt_test::SceneOptions o;
    TagPlacement t;
    t.corners = zt_test::place(320, 240, 80, 0.2);
    const cv::Mat img = zt_test::render({t}, o);
    ASSERT_EQ(det.detect(view(img)).size(), 1u);
    for (const char* st : {"edges", "clusters", "segments", "quads"}) {
        const zt::GrayView v = det.debug_image(st);
        ASSERT_FALSE(v.empty()) << st;
        int lit = 0;
        for (int y = 0; y < v.height; y++)
            for (int x = 0; x < v.width; x++)
                lit += v.at(x, y) > 100;
        EXPECT_GT(lit, 100) << st;
    }
    EXPECT_GT(det.stats().edges, 0);
    EXPECT_GE(det.stats().quads, 1);
}

#ifdef ZT_DETECT_CLI
// zynqtag-detect on a video file: one JSON line per frame, progress on stderr.
TEST(DetectCli, VideoFramesAreDetected) {
    const std::string dir = ::testing::TempDir();
    const std::string video = dir + "/zt_detect_clip.avi";
    cv::VideoWriter vw(video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(320, 240),
                       false);
    ASSERT_TRUE(vw.isOpened()) << "OpenCV cannot write MJPG AVI";
    for (int f = 0; f < 5; f++) {
        zt_test::SceneOptions o;
        o.width = 320;
        o.height = 240;
        o.supersample = 4;
        TagPlacement t;
        t.id = 21;
        t.corners = zt_test::place(100 + 20 * f, 120, 70, 0.2 * f);
        vw.write(zt_test::render({t}, o));
    }
    vw.release();
    const std::string out = dir + "/zt_detect_clip.jsonl", err = dir + "/zt_detect_clip.err";
    const std::string cmd =
        std::string(ZT_DETECT_CLI) + " --json " + video + " > " + out + " 2> " + err;
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::FILE* fp = std::fopen(out.c_str(), "r");
    ASSERT_NE(fp, nullptr);
    char line[8192];
    int frames = 0, hits = 0;
    while (std::fgets(line, sizeof line, fp)) {
        const auto rec = nlohmann::json::parse(line);
        EXPECT_EQ(rec["frame"], frames) << line;
        EXPECT_EQ(rec["schema"], 2) << line;
        for (const auto& d : rec["detections"])
            hits += d["id"] == 21;
        frames++;
    }
    std::fclose(fp);
    EXPECT_EQ(frames, 5);
    EXPECT_EQ(hits, 5);
    // stderr is a file, not a terminal: no progress bar (nor anything else)
    fp = std::fopen(err.c_str(), "r");
    ASSERT_NE(fp, nullptr);
    const size_t n = std::fread(line, 1, sizeof line - 1, fp);
    line[n] = 0;
    std::fclose(fp);
    EXPECT_EQ(std::string(line), "") << "stderr of a run into files";

    // On a terminal (script(1) gives the program a pty) the progress shows;
    // --quiet drops it.
    const std::string tty = dir + "/zt_detect_clip.tty";
    for (const bool quiet : {false, true}) {
        const std::string c = "script -qec '" + std::string(ZT_DETECT_CLI) +
                              (quiet ? " --quiet" : "") + " --json " + video +
                              " >/dev/null' /dev/null > " + tty;
        ASSERT_EQ(std::system(c.c_str()), 0) << c;
        fp = std::fopen(tty.c_str(), "r");
        ASSERT_NE(fp, nullptr);
        const size_t m = std::fread(line, 1, sizeof line - 1, fp);
        line[m] = 0;
        std::fclose(fp);
        if (quiet)
            EXPECT_EQ(std::string(line).find("100%"), std::string::npos) << line;
        else
            EXPECT_NE(std::string(line).find("100%"), std::string::npos) << "no progress: " << line;
    }
}
// One tag in the middle of a 640x480 file, for the program's pictures.
std::string cli_scene(const std::string& name) {
    zt_test::SceneOptions o;
    TagPlacement t;
    t.id = 7;
    t.corners = zt_test::place(300, 240, 90, 0.3);
    const std::string path = ::testing::TempDir() + "/" + name;
    cv::imwrite(path, zt_test::render({t}, o));
    return path;
}

// --draw: the label (magenta) beside the tag, not over its quad, outlined in
// black, and longer by the distance when a pose exists.
TEST(DetectCli, DrawLabelBesideTheTagWithItsDistance) {
    const std::string img = cli_scene("zt_draw_label.png");
    const std::string dir = ::testing::TempDir() + "/zt_draw_label";
    // the label's colour, anti-aliased
    auto magenta = [](const cv::Vec3b& c) { return c[0] > 180 && c[1] < 80 && c[2] > 180; };
    auto label_pixels = [&](const std::string& pose, cv::Rect& box) {
        const std::string cmd =
            std::string(ZT_DETECT_CLI) + " --draw " + dir + " " + pose + " " + img + " > /dev/null";
        EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
        const cv::Mat im = cv::imread(dir + "/zt_draw_label-tags.png", cv::IMREAD_COLOR);
        EXPECT_FALSE(im.empty());
        std::vector<cv::Point> pts;
        int outlined = 0;
        for (int y = 0; y < im.rows; ++y)
            for (int x = 0; x < im.cols; ++x)
                if (magenta(im.at<cv::Vec3b>(y, x))) {
                    pts.push_back({x, y});
                    bool dark = false;  // the outline, within 2 px
                    for (int dy = -2; dy <= 2; ++dy)
                        for (int dx = -2; dx <= 2; ++dx) {
                            const cv::Point q(std::clamp(x + dx, 0, im.cols - 1),
                                              std::clamp(y + dy, 0, im.rows - 1));
                            const cv::Vec3b c = im.at<cv::Vec3b>(q);
                            dark = dark || (c[0] < 60 && c[1] < 60 && c[2] < 60);
                        }
                    outlined += dark;
                }
        EXPECT_GT(pts.size(), 20u);
        EXPECT_GT(outlined, static_cast<int>(pts.size()) / 4) << "the label is not outlined";
        box = pts.empty() ? cv::Rect() : cv::boundingRect(pts);
        return pts.size();
    };
    cv::Rect plain, posed;
    const std::size_t n_plain = label_pixels("", plain);
    const std::size_t n_posed = label_pixels("--camera 550,550,319.5,239.5 --tag-size 0.1", posed);
    // the bounding box of the tag's corners (90 px across, rotated, around (300, 240))
    const cv::Rect tag(243, 183, 114, 114);
    EXPECT_EQ((plain & tag).area(), 0) << "label over the tag: " << plain;
    EXPECT_EQ((posed & tag).area(), 0) << "label over the tag: " << posed;
    EXPECT_GT(posed.width, plain.width + 20) << "no distance in the label with a pose";
    EXPECT_GT(n_posed, n_plain);
}

// --debug: the clusters picture in colour (a colour per cluster), the same
// bytes on every run.
TEST(DetectCli, DebugClustersPictureInColour) {
    const std::string img = cli_scene("zt_debug_clusters.png");
    std::string bytes[2];
    for (int run = 0; run < 2; ++run) {
        const std::string dir = ::testing::TempDir() + "/zt_debug_" + std::to_string(run);
        const std::string cmd =
            std::string(ZT_DETECT_CLI) + " --debug " + dir + " " + img + " > /dev/null";
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
        const std::string path = dir + "/zt_debug_clusters-clusters.png";
        const cv::Mat im = cv::imread(path, cv::IMREAD_UNCHANGED);
        ASSERT_EQ(im.channels(), 3) << path << " is not in colour";
        std::vector<cv::Vec3b> colours;
        for (int y = 0; y < im.rows; ++y)
            for (int x = 0; x < im.cols; ++x) {
                const cv::Vec3b c = im.at<cv::Vec3b>(y, x);
                if (c != cv::Vec3b(0, 0, 0) &&
                    std::find(colours.begin(), colours.end(), c) == colours.end())
                    colours.push_back(c);
            }
        // the tag's border and its cells are many clusters
        EXPECT_GE(colours.size(), 8u);
        const bool hued = std::any_of(colours.begin(), colours.end(), [](const cv::Vec3b& c) {
            return c[0] != c[1] || c[1] != c[2];
        });
        EXPECT_TRUE(hued) << "the clusters are shades of gray";
        std::FILE* f = std::fopen(path.c_str(), "rb");
        ASSERT_NE(f, nullptr);
        char b[4096];
        for (std::size_t n; (n = std::fread(b, 1, sizeof b, f)) > 0;)
            bytes[run].append(b, n);
        std::fclose(f);
    }
    EXPECT_EQ(bytes[0], bytes[1]) << "the colours differ between runs";
}
#endif
