// Decode (the original's step 8): per quad, each side refined against the
// image gradient (refine_quad), then decoded by every family of the quad's
// polarity (FamilyDecoder, decode.cpp). At full resolution a coarse decode
// first picks the quads worth the refinement: most quads are clutter. Quads are
// decoded in parallel, each into its own result slots, so the results are the
// same for any number of threads.
#include <algorithm>

#include "detect/pipeline.hpp"

namespace zt {
namespace detail {

namespace {
// Only a quad whose corners come within this many bits more than a family
// corrects is refined fully (a tag's fitted corners can be off enough to flip
// a bit or two that refinement puts right).
constexpr int kCoarseSlack = 3;
// A quad on which a bit cell of a family (shortest side / width at the border)
// is smaller than this many pixels has one refinement pass before that test:
// the fitted corners of a small tag are 1 to 2.5 px off (blur, noise, sides a
// few pixels long), so the bits sampled through them are no evidence either
// way (rendered tags 9 to 15 px across came 4 to 8 bits beyond the slack
// there), while one pass puts them within what the family corrects.
constexpr double kCoarseMinCellPx = 3.0;
}  // namespace

DecodeStage::DecodeStage(const DetectorParams& p, const std::vector<TagFamily>& fams, int threads)
    : refine_(p.refine_edges), sharpening_(p.decode_sharpening), fams_(&fams) {
    decoders_.reserve(fams.size());
    int maxw = 0;
    for (const TagFamily& f : fams) {
        decoders_.emplace_back(f,
                               FamilyDecoder::safe_hamming(f, p.max_hamming, p.max_false_accept));
        maxw = std::max(maxw, f.total_width);
    }
    scratch_.resize(threads);
    for (DecodeScratch& s : scratch_)
        s.resize(maxw);
}

bool DecodeStage::near_a_code(const FrameInput& f, const Vec2 c[4], bool light_inside, int worker) {
    const int nf = static_cast<int>(fams_->size());
    for (int k = 0; k < nf; k++) {
        if ((*fams_)[k].reversed_border != light_inside)
            continue;
        QuadResult coarse;
        int nearest;
        decoders_[k].decode(f.img, c, sharpening_, scratch_[worker], coarse, &nearest);
        if (coarse.valid || nearest <= decoders_[k].max_hamming() + kCoarseSlack)
            return true;
    }
    return false;
}

bool DecodeStage::small_cells(double min_side, bool light_inside) const {
    for (const TagFamily& fam : *fams_)
        if (fam.reversed_border == light_inside &&
            min_side < kCoarseMinCellPx * fam.width_at_border)
            return true;
    return false;
}

void DecodeStage::decode_quad(const FrameInput& f, Quad& q, QuadResult* res, bool coarse_first,
                              int worker) {
    const int nf = static_cast<int>(fams_->size());
    for (int k = 0; k < nf; k++)
        res[k].valid = false;
    if (refine_) {
        // refine_quad pass by pass, so that the coarse decode of a small quad
        // can come after the first pass. Corners from a decimated frame
        // (coarse_first false) are too coarse for small tags: every such quad
        // is refined.
        Vec2 c[4];
        for (int k = 0; k < 4; k++)
            c[k] = q.p[k];
        const double min_side = quad_min_side(c);
        int pass = 0;
        if (coarse_first) {
            if (small_cells(min_side, q.light_inside))
                pass = refine_quad_pass(f.img, c, q.light_inside, 0, min_side) ? 1 : kRefinePasses;
            if (!near_a_code(f, c, q.light_inside, worker))
                return;
        }
        for (; pass < kRefinePasses; pass++)
            if (!refine_quad_pass(f.img, c, q.light_inside, pass, min_side))
                break;
        for (int k = 0; k < 4; k++)
            q.p[k] = c[k];
    }
    for (int k = 0; k < nf; k++) {
        if ((*fams_)[k].reversed_border != q.light_inside)
            continue;
        decoders_[k].decode(f.img, q.p, sharpening_, scratch_[worker], res[k]);
    }
}

DecodeSet DecodeStage::run(const FrameInput& f, const QuadSet& qs, WorkerPool& pool,
                           bool coarse_first) {
    const int nf = static_cast<int>(fams_->size());
    const size_t n = static_cast<size_t>(qs.count) * nf;
    if (results_.size() < n)
        results_.resize(2 * n);
    auto one = [&](int i, int worker) {
        decode_quad(f, qs.quad[i], &results_[static_cast<size_t>(i) * nf], coarse_first, worker);
    };
    parallel_for(pool, qs.count, one);
    DecodeSet out;
    out.result = results_.data();
    out.quads = qs.count;
    out.families = nf;
    return out;
}

}  // namespace detail
}  // namespace zt
