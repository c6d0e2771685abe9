// False accepts on real photos and textures with no tag (the negative set,
// fetched from Debian packages by fetch_negatives.sh; tools/render/image_sets.hpp):
// at the default parameters zynqtag makes no detection there, in any family.
// The set must be rich enough to tell: it has to give the decoder thousands of
// candidate quads, or the test fails instead of passing on nothing.
// `zynqtag-bench negatives` gives the same figures with libapriltag's beside
// them (docs/detector.md).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include <zynqtag/detector.hpp>
#include <zynqtag/family.hpp>

#include "image_sets.hpp"

namespace {

const zt::sets::ImageSet& negatives() {
    static const zt::sets::ImageSet s = zt::sets::load_negatives(zt::sets::default_negatives_dir());
    return s;
}

}  // namespace

class NegativeSet : public ::testing::TestWithParam<std::string> {};

TEST_P(NegativeSet, NoFalseDetectionAtTheDefaults) {
    const std::string fam = GetParam();
    const zt::sets::ImageSet& set = negatives();
    ASSERT_GE(set.frames.size(), 150u) << "the negative set is incomplete";
    zt::Detector det({fam});
    long quads = 0;
    int falses = 0;
    for (const auto& f : set.frames) {
        for (const zt::Detection& d : det.detect(f.image.view())) {
            ++falses;
            std::printf("  %s: false %s id %d hamming %d margin %.1f at (%.0f, %.0f)\n",
                        f.name.c_str(), fam.c_str(), d.id, d.hamming, d.margin, d.center[0],
                        d.center[1]);
        }
        quads += det.stats().quads;
    }
    std::printf("%s: %zu frames, %ld quads decoded, %d false detections\n", fam.c_str(),
                set.frames.size(), quads, falses);
    EXPECT_GE(quads, 2000) << "too few candidate quads to measure a false-accept rate";
    EXPECT_EQ(falses, 0);
}

INSTANTIATE_TEST_SUITE_P(All, NegativeSet, ::testing::ValuesIn(zt::family_names()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });
