// Decode (the original's step 8): per quad, decoded by every family of the
// quad's polarity (FamilyDecoder, decode.cpp) on the fitted corners; a quad
// that decodes has each side refined against the image gradient
// (refine_quad) and is decoded again on the refined corners. Quads are decoded in parallel, each
// into its own result slots, so the results are the same for any number of
// threads.
#include <algorithm>

#include "detect/pipeline.hpp"

namespace zt {
namespace detail {

namespace {
constexpr int kCoarseSlack = 3;
}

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

void DecodeStage::decode_quad(const FrameInput& f, Quad& q, QuadResult* res, bool coarse_first,
                              int worker) {
    const int nf = static_cast<int>(fams_->size());
    for (int k = 0; k < nf; k++)
        res[k].valid = false;
    // The fitted corners first: most quads are clutter, far from every code
    // there already; only those within kCoarseSlack bits more than the family
    // corrects are refined and decoded again (a small tag's fitted corners
    // can be off enough to flip a bit or two that refinement puts right).
    // Not for corners from a decimated frame, too coarse for small tags.
    bool any = !coarse_first;
    for (int k = 0; k < nf && coarse_first; k++) {
        if ((*fams_)[k].reversed_border != q.light_inside)
            continue;
        int nearest;
        decoders_[k].decode(f.img, q.p, sharpening_, scratch_[worker], res[k], &nearest);
        any |= res[k].valid || nearest <= decoders_[k].max_hamming() + kCoarseSlack;
    }
    if (!any || (!refine_ && coarse_first))
        return;
    if (refine_)
        refine_quad(f.img, q.p, q.light_inside);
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
