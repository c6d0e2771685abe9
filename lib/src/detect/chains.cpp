// Chains (the original's step 6): the successors of each segment are the
// segments that start near its end (within chain_radius_frac of its length
// plus chain_radius_px), turn the right way for a loop of the wanted
// polarity, and whose lines meet within the parent's length of both ends. A
// grid of segment starts replaces the original's test of all pairs.
#include <algorithm>
#include <cmath>

#include "detect/pipeline.hpp"

namespace zt {
namespace detail {

namespace {
constexpr int kGridCell = 8;  // pixels
}

ChainStage::ChainStage(const DetectorParams& p, const bool need_pol[2])
    : radius_frac_(p.chain_radius_frac), radius_px_(p.chain_radius_px) {
    need_pol_[0] = need_pol[0];
    need_pol_[1] = need_pol[1];
}

void ChainStage::resize(int W, int H) {
    gw_ = (W + kGridCell - 1) / kGridCell;
    gh_ = (H + kGridCell - 1) / kGridCell;
    const size_t cells = static_cast<size_t>(gw_) * gh_;
    if (gcount_.size() < cells)
        gcount_.resize(cells);
    if (gstart_.size() < cells + 1)
        gstart_.resize(cells + 1);
}

ChainSet ChainStage::run(const FrameInput& f, const SegmentSet& ss) {
    (void)f;
    const int gw = gw_, gh = gh_;
    const int ns = ss.count;
    const Segment* segs = ss.seg;
    gids_.fit(static_cast<size_t>(ns));
    links_.fit(static_cast<size_t>(ns));
    // links beyond 16 per segment on average are dropped (never seen)
    const size_t max_child = 16 * static_cast<size_t>(ns) + 1024;
    child_.fit(max_child);
    std::fill(gcount_.begin(), gcount_.begin() + static_cast<size_t>(gw) * gh, 0u);
    auto cell_of = [&](const Vec2& q, int& cx, int& cy) {
        cx = std::clamp(static_cast<int>(std::floor(q.x / kGridCell)), 0, gw - 1);
        cy = std::clamp(static_cast<int>(std::floor(q.y / kGridCell)), 0, gh - 1);
    };
    for (int i = 0; i < ns; i++) {
        int cx, cy;
        cell_of(segs[i].p0, cx, cy);
        gcount_[static_cast<size_t>(cy) * gw + cx]++;
    }
    uint32_t s = 0;
    for (size_t c = 0; c < static_cast<size_t>(gw) * gh; c++) {
        gstart_[c] = s;
        s += gcount_[c];
        gcount_[c] = gstart_[c];
    }
    gstart_[static_cast<size_t>(gw) * gh] = s;
    for (int i = 0; i < ns; i++) {
        int cx, cy;
        cell_of(segs[i].p0, cx, cy);
        gids_[gcount_[static_cast<size_t>(cy) * gw + cx]++] = static_cast<uint32_t>(i);
    }
    size_t nch = 0;
    int dropped = 0;
    for (int i = 0; i < ns; i++) {
        const Segment& par = segs[i];
        SegmentLinks& link = links_[i];
        const double r = radius_frac_ * par.length + radius_px_;
        const int x0 =
            std::clamp(static_cast<int>(std::floor((par.p1.x - r) / kGridCell)), 0, gw - 1);
        const int x1 =
            std::clamp(static_cast<int>(std::floor((par.p1.x + r) / kGridCell)), 0, gw - 1);
        const int y0 =
            std::clamp(static_cast<int>(std::floor((par.p1.y - r) / kGridCell)), 0, gh - 1);
        const int y1 =
            std::clamp(static_cast<int>(std::floor((par.p1.y + r) / kGridCell)), 0, gh - 1);
        for (int pol = 0; pol < 2; pol++) {
            link.begin[pol] = static_cast<uint32_t>(nch);
            link.count[pol] = 0;
            if (!need_pol_[pol])
                continue;
            for (int cy = y0; cy <= y1; cy++) {
                for (int cx = x0; cx <= x1; cx++) {
                    const size_t cell = static_cast<size_t>(cy) * gw + cx;
                    for (uint32_t k = gstart_[cell]; k < gstart_[cell + 1]; k++) {
                        const uint32_t j = gids_[k];
                        if (j == static_cast<uint32_t>(i))
                            continue;
                        const Segment& ch = segs[j];
                        if (dist(ch.p0, par.p1) > r)
                            continue;
                        const double turn = wrap_pi(ch.theta - par.theta);
                        if (pol == 0 ? turn >= 0 : turn <= 0)
                            continue;
                        Vec2 q;
                        if (!intersect(par.p0, par.p1, ch.p0, ch.p1, q))
                            continue;
                        if (std::max(dist(q, par.p1), dist(q, ch.p0)) > par.length)
                            continue;
                        if (nch >= max_child) {
                            dropped++;
                            continue;
                        }
                        child_[nch++] = j;
                        link.count[pol]++;
                    }
                }
            }
        }
    }
    ChainSet out;
    out.links = links_.data();
    out.child = child_.data();
    out.dropped = dropped;
    return out;
}

}  // namespace detail
}  // namespace zt
