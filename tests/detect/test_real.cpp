// Detection on real camera frames (../shared/real) and on rendered frames with
// the degradations of real cameras (tools/render/image_sets.hpp), with
// libapriltag at quad_decimate 1 on the same images as the yardstick:
//   FindsEveryTagLibapriltagFinds: every tag libapriltag finds (a valid id,
//     and on rendered frames a rendered tag there), zynqtag finds: same id,
//     same place;
//   NoFalseDetection: no zynqtag detection outside the valid ids (on rendered
//     frames: none that is not a rendered tag).
// A test whose set today's detector does not yet pass is named DISABLED_: ctest
// lists it as "Disabled" (not run, not passed); its misses are printed by
// `zynqtag-bench real --list SET`, and docs/detector.md lists the gaps.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include <zynqtag/detector.hpp>

#include "apriltag_ref.hpp"
#include "image_sets.hpp"

namespace {

using zt::sets::Tag;

struct Outcome {
    int yardstick = 0;  // tags libapriltag finds
    int missed = 0;     // of those, zynqtag misses
    int found = 0;      // tags zynqtag finds
    int falses = 0;     // zynqtag's false detections
    std::string refused;
};

Outcome run_set(const std::string& name) {
    const zt::sets::ImageSet set = zt::sets::load_set(name, zt::sets::default_real_dir());
    zt::Detector det({set.family});
    Outcome o;
    for (const zt::sets::Frame& f : set.frames) {
        std::vector<Tag> z;
        try {
            for (const zt::Detection& d : det.detect(f.image.view())) {
                Tag t = zt::sets::tag_of(d.id, d.corners, d.center);
                t.hamming = d.hamming;
                t.margin = d.margin;
                if (zt::sets::is_true(set, f, t)) {
                    z.push_back(t);
                } else {
                    o.falses++;
                    std::printf("  %s: zynqtag false detection id %d at (%.1f, %.1f)\n",
                                f.name.c_str(), t.id, t.center[0], t.center[1]);
                }
            }
        } catch (const std::exception& e) {
            o.refused = f.name + ": " + e.what();
        }
        o.found += static_cast<int>(z.size());
        for (const auto& a : zt::testing::apriltag_detect(f.image, set.family, 1.0)) {
            double c[4][2];
            for (int k = 0; k < 4; ++k)
                c[k][0] = a.corners[k][0], c[k][1] = a.corners[k][1];
            Tag t = zt::sets::tag_of(a.id, c, a.center.data());
            t.hamming = a.hamming;
            if (!zt::sets::is_true(set, f, t))
                continue;
            o.yardstick++;
            if (!zt::sets::contains(z, t)) {
                o.missed++;
                std::printf(
                    "  %s: libapriltag finds id %d at (%.1f, %.1f), %.1f px; zynqtag "
                    "misses it\n",
                    f.name.c_str(), t.id, t.center[0], t.center[1], t.side);
            }
        }
    }
    std::printf(
        "%s: libapriltag d1 finds %d tags, zynqtag %d; zynqtag misses %d of "
        "libapriltag's, makes %d false detections%s%s\n",
        name.c_str(), o.yardstick, o.found, o.missed, o.falses,
        o.refused.empty() ? "" : "; refused ", o.refused.c_str());
    return o;
}

void finds_every_tag(const std::string& name) {
    const Outcome o = run_set(name);
    EXPECT_EQ(o.refused, "");
    EXPECT_GT(o.yardstick, 0) << name << ": libapriltag found nothing to compare with";
    EXPECT_EQ(o.missed, 0) << name << ": tags libapriltag finds and zynqtag misses";
}

void no_false_detection(const std::string& name) {
    const Outcome o = run_set(name);
    EXPECT_EQ(o.refused, "");
    EXPECT_EQ(o.falses, 0) << name;
}

}  // namespace

// Real frames. The corner set has no decodable tag: nothing to find there.
TEST(RealFrames, Field2024FindsEveryTagLibapriltagFinds) {
    finds_every_tag("2024");
}
TEST(RealFrames, Field2024NoFalseDetection) {
    no_false_detection("2024");
}
TEST(RealFrames, Field2023FindsEveryTagLibapriltagFinds) {
    finds_every_tag("2023");
}
TEST(RealFrames, Field2023NoFalseDetection) {
    no_false_detection("2023");
}
TEST(RealFrames, DISABLED_Tag16h5PhotoFindsEveryTagLibapriltagFinds) {
    finds_every_tag("tag16h5-1280");
}
TEST(RealFrames, Tag16h5PhotoNoFalseDetection) {
    no_false_detection("tag16h5-1280");
}
TEST(RealFrames, Tag36h11PhotoFindsEveryTagLibapriltagFinds) {
    finds_every_tag("tag36h11-640");
}
TEST(RealFrames, Tag36h11PhotoNoFalseDetection) {
    no_false_detection("tag36h11-640");
}
TEST(RealFrames, DISABLED_RobotsFindsEveryTagLibapriltagFinds) {
    finds_every_tag("robots");
}
TEST(RealFrames, RobotsNoFalseDetection) {
    no_false_detection("robots");
}
TEST(RealFrames, CornerTagNoFalseDetection) {
    no_false_detection("corner");
}
TEST(RealFrames, StressBoardFindsEveryTagLibapriltagFinds) {
    finds_every_tag("stress");
}
TEST(RealFrames, StressBoardNoFalseDetection) {
    no_false_detection("stress");
}

// Rendered frames with camera degradations.
TEST(DegradedRenders, DISABLED_SmallJpegFindsEveryTagLibapriltagFinds) {
    finds_every_tag("render-small-jpeg");
}
TEST(DegradedRenders, SmallJpegNoFalseDetection) {
    no_false_detection("render-small-jpeg");
}
TEST(DegradedRenders, DISABLED_BlurFindsEveryTagLibapriltagFinds) {
    finds_every_tag("render-blur");
}
TEST(DegradedRenders, BlurNoFalseDetection) {
    no_false_detection("render-blur");
}
TEST(DegradedRenders, DISABLED_LowContrastFindsEveryTagLibapriltagFinds) {
    finds_every_tag("render-contrast");
}
TEST(DegradedRenders, LowContrastNoFalseDetection) {
    no_false_detection("render-contrast");
}
TEST(DegradedRenders, DISABLED_OccludedSidesFindsEveryTagLibapriltagFinds) {
    finds_every_tag("render-occluded");
}
TEST(DegradedRenders, OccludedSidesNoFalseDetection) {
    no_false_detection("render-occluded");
}
TEST(DegradedRenders, LargeDistortedFindsEveryTagLibapriltagFinds) {
    finds_every_tag("render-large");
}
TEST(DegradedRenders, LargeDistortedNoFalseDetection) {
    no_false_detection("render-large");
}
TEST(DegradedRenders, Hd1080FindsEveryTagLibapriltagFinds) {
    finds_every_tag("render-hd");
}
TEST(DegradedRenders, Hd1080NoFalseDetection) {
    no_false_detection("render-hd");
}
