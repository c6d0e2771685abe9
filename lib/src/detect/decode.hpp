// Decoding a quad against one tag family: the image sampled through the quad's
// homography, a black/white threshold model fitted to the border (apriltag 3's
// graymodel), the bits matched in all four rotations with up to max_hamming
// corrected bits through a multi-index hash (any code within h bits of a word
// agrees with it exactly on one of h + 1 bit ranges).
#pragma once

#include <cstdint>
#include <vector>

#include <zynqtag/family.hpp>
#include <zynqtag/image.hpp>

#include "detect/geometry.hpp"

namespace zt {
namespace detail {

struct QuadResult {
    bool valid = false;
    int id = -1;
    int hamming = 0;
    double margin = 0;
    double H[9] = {};
    Vec2 corners[4];
    Vec2 center;
};

// Per-thread scratch of the decoder, sized once for the widest family.
struct DecodeScratch {
    std::vector<double> values, sharp;
    void resize(int total_width) {
        values.assign(static_cast<size_t>(total_width) * total_width, 0.0);
        sharp.assign(values.size(), 0.0);
    }
};

class FamilyDecoder {
  public:
    FamilyDecoder(const TagFamily& f, int max_hamming);

    // c: the quad's corners counter-clockwise on the image, c[0] taken as the
    // tag's (-1, -1) corner before the rotation is known.
    // nearest, if given: the fewest bits any code in any rotation differs
    // from the sampled word by, whatever max_hamming (a large number when the
    // quad cannot be sampled or has the wrong border polarity).
    void decode(const GrayView& im, const Vec2 c[4], double sharpening, DecodeScratch& s,
                QuadResult& out, int* nearest = nullptr) const;

    // The largest h <= max_hamming whose chance of decoding a random word is
    // at most max_false_accept (0 at least).
    static int safe_hamming(const TagFamily& f, int max_hamming, double max_false_accept);
    int max_hamming() const { return max_hamming_; }

    // Best code within max_hamming of word: id and distance, or false.
    bool lookup(uint64_t word, int& id, int& hamming) const;

  private:
    const TagFamily* f_;
    int max_hamming_;
    int min_coord_;
    std::vector<int> cell_[4];  // grid index of bit i, tag rotated r quarter turns
    struct Chunk {
        int shift;
        uint64_t mask;
        std::vector<uint32_t> start;  // bucket -> first id in ids
        std::vector<uint32_t> ids;
    };
    std::vector<Chunk> chunks_;
};

}  // namespace detail
}  // namespace zt
