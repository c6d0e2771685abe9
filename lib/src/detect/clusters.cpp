// Clusters (the original's step 4, mergeEdges, and the grouping of step 5):
// the edges in weight order join their pixels' clusters in a union-find
// forest (flat, path halving, union by size, as apriltag 3's unionfind.h)
// while the spreads of theta and magnitude of the union stay within the
// smaller spread plus a bound that shrinks with the union's size; then the
// pixels of each large enough cluster are gathered, cluster by cluster.
#include <algorithm>

#include "detect/pipeline.hpp"

namespace zt {
namespace detail {

namespace {

inline uint32_t find_root(uint32_t* parent, uint32_t i) {
    // path halving
    while (parent[i] != i) {
        const uint32_t gp = parent[parent[i]];
        parent[i] = gp;
        i = gp;
    }
    return i;
}

// Edges this far ahead have their pixels' parents fetched into the cache.
constexpr uint32_t kPrefetch = 16;

}  // namespace

ClusterStage::ClusterStage(const DetectorParams& p)
    : theta_thresh_(p.theta_thresh),
      mag_thresh_(p.mag_thresh),
      min_pixels_(p.min_cluster_pixels),
      min_mag_(p.min_mag) {}

void ClusterStage::resize(size_t pixels) {
    parent_.resize(pixels);
    stats_.resize(pixels);
}

// Compared by multiplication instead of division, so exact in integers.
void ClusterStage::merge(const FrameInput& f, const EdgeList& el) {
    uint32_t* parent = el.forest.parent;
    UfStats* nd = el.forest.stats;
    const int W = f.W;
    const int64_t kt = theta_thresh_, km = mag_thresh_;
    const int64_t off[4] = {1, W, W + 1, W - 1};
    // locals: the node stores below could alias el's fields, which the
    // compiler would otherwise reload every edge
    const uint32_t* const edge = el.edge;
    const uint32_t count = el.count;
    for (uint32_t e = 0; e < count; e++) {
        if (e + kPrefetch < count)
            __builtin_prefetch(&parent[edge[e + kPrefetch] >> 2]);
        const uint32_t a = edge[e] >> 2;
        const uint32_t b = static_cast<uint32_t>(a + off[edge[e] & 3]);
        uint32_t ra = find_root(parent, a), rb = find_root(parent, b);
        if (ra == rb)
            continue;
        const UfStats& A = nd[ra];
        const UfStats& B = nd[rb];
        const int32_t costa = A.tmax - A.tmin, costb = B.tmax - B.tmin;
        // shift b's span by whole turns so its centre is within pi of a's
        const int32_t d2 = (A.tmin + A.tmax) - (B.tmin + B.tmax);
        const int32_t w2 = ((d2 + 65536) & 131071) - 65536;
        const int32_t bshift = (d2 - w2) / 2;
        int32_t tmin = std::min(A.tmin, B.tmin + bshift);
        int32_t tmax = std::max(A.tmax, B.tmax + bshift);
        if (tmax - tmin > 65536)
            tmax = tmin + 65536;
        const int64_t sz = static_cast<int64_t>(A.size) + B.size;
        const int64_t costab = tmax - tmin;
        if ((costab - std::min(costa, costb)) * sz > kt)
            continue;
        const uint16_t mmin = std::min(A.mmin, B.mmin), mmax = std::max(A.mmax, B.mmax);
        auto sq = [](uint16_t v) { return static_cast<int64_t>(v) * v; };
        const int64_t ma = sq(A.mmax) - sq(A.mmin), mb = sq(B.mmax) - sq(B.mmin);
        if ((sq(mmax) - sq(mmin) - std::min(ma, mb)) * sz > km)
            continue;
        // union by size
        if (A.size < B.size)
            std::swap(ra, rb);
        UfStats& R = nd[ra];
        parent[rb] = ra;
        R.size = static_cast<uint32_t>(sz);
        // keep the span near [0, 2 pi) so it never drifts
        const int32_t keep = (tmin >= 65536 || tmin < -65536) ? (tmin / 65536) * 65536 : 0;
        R.tmin = tmin - keep;
        R.tmax = tmax - keep;
        R.mmin = mmin;
        R.mmax = mmax;
    }
}

ClusterSet ClusterStage::gather(const FrameInput& f, const EdgeList& el) {
    uint32_t* parent = el.forest.parent;
    UfStats* nd = el.forest.stats;
    const int W = f.W, H = f.H;
    const uint32_t minpix = static_cast<uint32_t>(min_pixels_);
    const size_t maxcl = el.strong / minpix + 1;
    count_.fit(maxcl);
    start_.fit(maxcl + 1);
    tmp_xy_.fit(el.strong);
    tmp_lab_.fit(el.strong);
    points_.fit(el.strong);
    uint32_t k = 0;
    uint32_t ncl = 0;
    for (int y = 0; y < H; y++) {
        const uint16_t* m = f.planes.mag.row(y);
        for (int x = 0; x < W; x++) {
            if (m[x] < min_mag_)
                continue;
            const uint32_t r = find_root(parent, static_cast<uint32_t>(y) * W + x);
            if (nd[r].size < minpix)
                continue;
            uint32_t lab;
            if (nd[r].tmax == kLabelled) {
                lab = static_cast<uint32_t>(nd[r].tmin);
            } else {
                lab = ncl++;
                nd[r].tmin = static_cast<int32_t>(lab);
                nd[r].tmax = kLabelled;
                count_[lab] = 0;
            }
            count_[lab]++;
            tmp_xy_[k] = static_cast<uint32_t>(y) << 16 | static_cast<uint32_t>(x);
            tmp_lab_[k] = lab;
            k++;
        }
    }
    uint32_t s = 0;
    for (uint32_t c = 0; c < ncl; c++) {
        start_[c] = s;
        s += count_[c];
        count_[c] = start_[c];  // fill pointer
    }
    start_[ncl] = s;
    for (uint32_t i = 0; i < k; i++)
        points_[count_[tmp_lab_[i]]++] = tmp_xy_[i];
    ClusterSet out;
    out.points = points_.data();
    out.start = start_.data();
    out.count = static_cast<int>(ncl);
    return out;
}

}  // namespace detail
}  // namespace zt
