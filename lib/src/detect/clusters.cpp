// Clusters (the original's step 4, mergeEdges, and the grouping of step 5):
// the edges in weight order join their pixels' clusters in a union-find
// forest (flat, path halving, union by size, as apriltag 3's unionfind.h)
// while the spreads of theta and magnitude of the union stay within the
// smaller spread plus a bound that shrinks with the union's size; then the
// pixels of each large enough cluster are gathered, cluster by cluster.
//
// With more than one thread, both run on the worker pool and give the same
// clusters as one thread (see merge_parallel and gather_parallel).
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

// A root without writing: the gather's threads walk the forest at once.
inline uint32_t find_root_ro(const uint32_t* parent, uint32_t i) {
    uint32_t p;
    while ((p = parent[i]) != i)
        i = p;
    return i;
}

// The root of i if the walk stays within the stripe [p0, p0 + n) (path
// halving, writing only the stripe's nodes), else kNone: i's cluster reaches
// into another stripe.
inline uint32_t find_in_stripe(uint32_t* parent, uint32_t i, uint32_t p0, uint32_t n) {
    for (;;) {
        const uint32_t p = parent[i];
        if (p == i)
            return i;
        if (p - p0 >= n)
            return kNone;
        const uint32_t gp = parent[p];
        parent[i] = gp;
        i = gp;
        if (gp - p0 >= n)
            return kNone;
    }
}

// Edges this far ahead have their pixels' parents fetched into the cache.
constexpr uint32_t kPrefetch = 16;

// UfStats::size's flags (sizes stay below 2^30: pixel * 4 + k fits 32 bits).
// kShared: the cluster has pixels in more than one stripe; kTainted: during
// the parallel pass over a bucket, an edge touching the cluster was deferred.
constexpr uint32_t kShared = 1u << 31;
constexpr uint32_t kTainted = 1u << 30;
constexpr uint32_t kSizeMask = kTainted - 1;

// The parallel merge runs in about this many phases a frame (runs of
// buckets), each of at least kMinParallelEdges edges: every phase costs the
// pool's wake-ups, and the longer a phase, the more edges its taint defers.
constexpr uint32_t kPhases = 4;
constexpr uint32_t kMinParallelEdges = 4096;

}  // namespace

ClusterStage::ClusterStage(const DetectorParams& p, int bands, int stripes)
    : theta_thresh_(p.theta_thresh),
      mag_thresh_(p.mag_thresh),
      min_pixels_(p.min_cluster_pixels),
      min_mag_(p.min_mag),
      stripes_(stripes),
      deferred_(static_cast<size_t>(stripes) * (p.edge_weight_scale + 1)),
      band_kept_(static_cast<size_t>(bands)) {}

void ClusterStage::resize(size_t pixels) {
    parent_.resize(pixels);
    stats_.resize(pixels);
}

// The original's test, compared by multiplication instead of division, so
// exact in integers: whether clusters ra and rb (sizes sa, sb, unflagged)
// join, and if so the join, with `flags` on the new root's size.
inline bool ClusterStage::join(uint32_t* parent, UfStats* nd, uint32_t ra, uint32_t rb, uint32_t sa,
                               uint32_t sb, uint32_t flags) const {
    const UfStats& A = nd[ra];
    const UfStats& B = nd[rb];
    const int64_t kt = theta_thresh_, km = mag_thresh_;
    const int32_t costa = A.tmax - A.tmin, costb = B.tmax - B.tmin;
    // shift b's span by whole turns so its centre is within pi of a's
    const int32_t d2 = (A.tmin + A.tmax) - (B.tmin + B.tmax);
    const int32_t w2 = ((d2 + 65536) & 131071) - 65536;
    const int32_t bshift = (d2 - w2) / 2;
    int32_t tmin = std::min(A.tmin, B.tmin + bshift);
    int32_t tmax = std::max(A.tmax, B.tmax + bshift);
    if (tmax - tmin > 65536)
        tmax = tmin + 65536;
    const int64_t sz = static_cast<int64_t>(sa) + sb;
    const int64_t costab = tmax - tmin;
    if ((costab - std::min(costa, costb)) * sz > kt)
        return false;
    const uint16_t mmin = std::min(A.mmin, B.mmin), mmax = std::max(A.mmax, B.mmax);
    auto sq = [](uint16_t v) { return static_cast<int64_t>(v) * v; };
    const int64_t ma = sq(A.mmax) - sq(A.mmin), mb = sq(B.mmax) - sq(B.mmin);
    if ((sq(mmax) - sq(mmin) - std::min(ma, mb)) * sz > km)
        return false;
    // union by size
    if (sa < sb)
        std::swap(ra, rb);
    UfStats& R = nd[ra];
    parent[rb] = ra;
    R.size = static_cast<uint32_t>(sz) | flags;
    // keep the span near [0, 2 pi) so it never drifts
    const int32_t keep = (tmin >= 65536 || tmin < -65536) ? (tmin / 65536) * 65536 : 0;
    R.tmin = tmin - keep;
    R.tmax = tmax - keep;
    R.mmin = mmin;
    R.mmax = mmax;
    return true;
}

void ClusterStage::merge(const FrameInput& f, const EdgeList& el, WorkerPool& pool) {
    if (pool.threads() > 1 && merge_parallel(f, el, pool))
        return;
    uint32_t* parent = el.forest.parent;
    UfStats* nd = el.forest.stats;
    const int W = f.W;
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
        const uint32_t ra = find_root(parent, a), rb = find_root(parent, b);
        if (ra != rb)
            join(parent, nd, ra, rb, nd[ra].size, nd[rb].size, 0);
    }
}

// Edges e[0, n) of one stripe (their first pixel in it) in order on the
// calling thread, keeping the flags: p_end is the first pixel after the
// stripe, so an edge whose second pixel is at or beyond it crosses into the
// next stripe.
void ClusterStage::merge_serial(const EdgeList& el, const uint32_t* e, uint32_t n, uint32_t p_end,
                                const int64_t off[4]) {
    uint32_t* parent = el.forest.parent;
    UfStats* nd = el.forest.stats;
    for (uint32_t i = 0; i < n; i++) {
        if (i + kPrefetch < n)
            __builtin_prefetch(&parent[e[i + kPrefetch] >> 2]);
        const uint32_t a = e[i] >> 2;
        const uint32_t b = static_cast<uint32_t>(a + off[e[i] & 3]);
        const uint32_t ra = find_root(parent, a), rb = find_root(parent, b);
        nd[ra].size &= ~kTainted;
        nd[rb].size &= ~kTainted;
        if (ra == rb)
            continue;
        const uint32_t sa = nd[ra].size, sb = nd[rb].size;
        const uint32_t flags = ((sa | sb) & kShared) | (b >= p_end ? kShared : 0);
        join(parent, nd, ra, rb, sa & kSizeMask, sb & kSizeMask, flags);
    }
}

// The same merges on the pool, in phases of consecutive buckets (a bucket's
// edges are in scan order, so stripe by stripe). In a phase each stripe's
// thread takes its stripe's edges bucket by bucket and merges those whose
// clusters lie within the stripe and that no edge deferred before them
// touched; the rest it defers (with every edge crossing into the next
// stripe), tainting the clusters they touch; and the calling thread then
// merges the deferred edges, bucket by bucket and stripe by stripe: in their
// one-thread order. The merges done in parallel touch clusters no deferred
// edge before them (in the one-thread order) touches, and the threads'
// clusters are disjoint, so the result is the one thread's, merge for merge.
// Each thread reads and writes only its own stripe's nodes.
bool ClusterStage::merge_parallel(const FrameInput& f, const EdgeList& el, WorkerPool& pool) {
    const int W = f.W;
    const int S = el.buckets;
    const int per = el.bands / stripes_;
    if (per < 1 || el.bands % stripes_ != 0 || el.count < kMinParallelEdges)
        return false;
    for (int b = 0; b < el.bands; b++)
        if (el.band_y[b + 1] - el.band_y[b] < 2)
            return false;  // crossing edges must come from the stripe just above
    deferred_buf_.fit(el.count);
    struct Ctx {
        ClusterStage* self;
        const EdgeList* el;
        int W, per, c0, c1;
        int64_t off[4];
    } ctx{this, &el, W, per, 0, 0, {1, W, W + 1, W - 1}};
    auto fn = [](void* p, int s, int) {
        auto* x = static_cast<Ctx*>(p);
        for (int c = x->c0; c < x->c1; c++)
            x->self->merge_stripe(*x->el, x->W, x->per, s, c, x->off);
    };
    const uint32_t phase = std::max(kMinParallelEdges, el.count / kPhases);
    int c0 = 0;
    while (c0 < S) {
        // the next buckets up to about a phase's edges
        int c1 = c0 + 1;
        const uint32_t lo = el.bucket_start(0, c0);
        while (c1 < S && el.bucket_end(el.bands - 1, c1 - 1) - lo < phase)
            c1++;
        ctx.c0 = c0;
        ctx.c1 = c1;
        pool.run(stripes_, fn, &ctx);
        for (int c = c0; c < c1; c++) {
            for (int s = 0; s < stripes_; s++) {
                const uint32_t a = el.bucket_start(s * per, c);
                merge_serial(el, deferred_buf_.data() + a,
                             deferred_[static_cast<size_t>(s) * S + c],
                             static_cast<uint32_t>(el.band_y[(s + 1) * per]) * W, ctx.off);
            }
        }
        c0 = c1;
    }
    return true;
}

// Stripe s's part of bucket c in a phase (see merge_parallel).
void ClusterStage::merge_stripe(const EdgeList& el, int W, int per, int s, int c,
                                const int64_t off[4]) {
    uint32_t* parent = el.forest.parent;
    UfStats* nd = el.forest.stats;
    const uint32_t p0 = static_cast<uint32_t>(el.band_y[s * per]) * W;
    const uint32_t p1 = static_cast<uint32_t>(el.band_y[(s + 1) * per]) * W;
    const uint32_t n = p1 - p0;
    auto taint = [&](uint32_t r) {
        if (r != kNone)
            nd[r].size |= kTainted;
    };
    // the edges crossing into this stripe come before its own in the bucket:
    // their clusters here are tainted from the start
    if (s > 0) {
        const uint32_t lo = el.bucket_start((s - 1) * per, c), hi = el.bucket_end(s * per - 1, c);
        const uint32_t last_row = p0 - static_cast<uint32_t>(W);
        for (uint32_t e = hi; e > lo;) {
            e--;
            const uint32_t a = el.edge[e] >> 2;
            if (a < last_row)
                break;
            const uint32_t k = el.edge[e] & 3;
            if (k != 0)
                taint(find_in_stripe(parent, static_cast<uint32_t>(a + off[k]), p0, n));
        }
    }
    const uint32_t lo = el.bucket_start(s * per, c), hi = el.bucket_end(s * per + per - 1, c);
    const uint32_t* const edge = el.edge;
    uint32_t* const out = deferred_buf_.data() + lo;
    uint32_t nd_out = 0;
    for (uint32_t e = lo; e < hi; e++) {
        if (e + kPrefetch < hi)
            __builtin_prefetch(&parent[edge[e + kPrefetch] >> 2]);
        const uint32_t a = edge[e] >> 2;
        const uint32_t b = static_cast<uint32_t>(a + off[edge[e] & 3]);
        const uint32_t ra = find_in_stripe(parent, a, p0, n);
        if (b >= p1) {
            out[nd_out++] = edge[e];
            taint(ra);
            continue;
        }
        const uint32_t rb = find_in_stripe(parent, b, p0, n);
        if (ra == rb && ra != kNone)
            continue;
        if (ra == kNone || rb == kNone || ((nd[ra].size | nd[rb].size) & (kShared | kTainted))) {
            out[nd_out++] = edge[e];
            taint(ra);
            taint(rb);
            continue;
        }
        join(parent, nd, ra, rb, nd[ra].size, nd[rb].size, 0);
    }
    deferred_[static_cast<size_t>(s) * el.buckets + c] = nd_out;
}

// Cluster number of root r: the next one on its first pixel in scan order.
inline uint32_t ClusterStage::label(UfStats* nd, uint32_t r, uint32_t& ncl) {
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
    return lab;
}

// The clusters' first slots from their counts; count_ becomes the fill pointers.
void ClusterStage::starts(uint32_t ncl) {
    uint32_t s = 0;
    for (uint32_t c = 0; c < ncl; c++) {
        start_[c] = s;
        s += count_[c];
        count_[c] = start_[c];
    }
    start_[ncl] = s;
}

ClusterSet ClusterStage::gather(const FrameInput& f, const EdgeList& el, WorkerPool& pool) {
    UfStats* nd = el.forest.stats;
    const int W = f.W, H = f.H;
    const uint32_t minpix = static_cast<uint32_t>(min_pixels_);
    const size_t maxcl = el.strong / minpix + 1;
    count_.fit(maxcl);
    start_.fit(maxcl + 1);
    tmp_xy_.fit(el.strong);
    tmp_lab_.fit(el.strong);
    points_.fit(el.strong);
    uint32_t* const xy = tmp_xy_.data();
    uint32_t* const lab = tmp_lab_.data();
    uint32_t ncl = 0;
    ClusterSet out;
    out.points = points_.data();
    out.start = start_.data();
    if (pool.threads() > 1 && el.bands > 1) {
        // the roots of each band's pixels on the pool (walks that write
        // nothing), then the numbering in scan order, band after band
        struct Ctx {
            ClusterStage* self;
            const FrameInput* f;
            const EdgeList* el;
        } ctx{this, &f, &el};
        pool.run(
            el.bands,
            [](void* p, int b, int) {
                auto* x = static_cast<Ctx*>(p);
                x->self->gather_band(*x->f, *x->el, b);
            },
            &ctx);
        // neighbours mostly share a root: the last one's number is reused
        uint32_t base = 0, last_r = kNone, last_lab = 0;
        for (int b = 0; b < el.bands; b++) {
            for (uint32_t i = base; i < base + band_kept_[b]; i++) {
                const uint32_t r = lab[i];
                if (r != last_r) {
                    last_r = r;
                    last_lab = label(nd, r, ncl);
                } else {
                    count_[last_lab]++;
                }
                lab[i] = last_lab;
            }
            base += el.band_strong[b];
        }
        starts(ncl);
        base = 0;
        for (int b = 0; b < el.bands; b++) {
            for (uint32_t i = base; i < base + band_kept_[b]; i++)
                points_[count_[lab[i]]++] = xy[i];
            base += el.band_strong[b];
        }
        out.count = static_cast<int>(ncl);
        return out;
    }
    uint32_t* parent = el.forest.parent;
    uint32_t k = 0;
    for (int y = 0; y < H; y++) {
        const uint16_t* m = f.planes.mag.row(y);
        for (int x = 0; x < W; x++) {
            if (m[x] < min_mag_)
                continue;
            const uint32_t r = find_root(parent, static_cast<uint32_t>(y) * W + x);
            if ((nd[r].size & kSizeMask) < minpix)
                continue;
            lab[k] = label(nd, r, ncl);
            xy[k] = static_cast<uint32_t>(y) << 16 | static_cast<uint32_t>(x);
            k++;
        }
    }
    starts(ncl);
    for (uint32_t i = 0; i < k; i++)
        points_[count_[lab[i]]++] = xy[i];
    out.count = static_cast<int>(ncl);
    return out;
}

// Band b's pixels of large enough clusters, with their roots, from the band's
// first slot (the strong pixels of the bands before it).
void ClusterStage::gather_band(const FrameInput& f, const EdgeList& el, int b) {
    const uint32_t* parent = el.forest.parent;
    const UfStats* nd = el.forest.stats;
    const int W = f.W;
    const uint32_t minpix = static_cast<uint32_t>(min_pixels_);
    uint32_t k = 0;
    for (int i = 0; i < b; i++)
        k += el.band_strong[i];
    const uint32_t k0 = k;
    uint32_t* const xy = tmp_xy_.data();
    uint32_t* const lab = tmp_lab_.data();
    for (int y = el.band_y[b]; y < el.band_y[b + 1]; y++) {
        const uint16_t* m = f.planes.mag.row(y);
        for (int x = 0; x < W; x++) {
            if (m[x] < min_mag_)
                continue;
            const uint32_t r = find_root_ro(parent, static_cast<uint32_t>(y) * W + x);
            if ((nd[r].size & kSizeMask) < minpix)
                continue;
            xy[k] = static_cast<uint32_t>(y) << 16 | static_cast<uint32_t>(x);
            lab[k] = r;
            k++;
        }
    }
    band_kept_[b] = k - k0;
}

}  // namespace detail
}  // namespace zt
