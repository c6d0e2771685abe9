// The detector's pipeline: steps 3 to 9 of the thesis's Table 2.1, one stage
// per file, each owning the buffers of what it produces and passing it on as
// a named type:
//
//   planes (mag, theta, gray)
//     -> EdgeStage      edges.cpp      EdgeList     edges in weight order
//     -> ClusterStage   clusters.cpp   ClusterSet   pixels grouped by cluster
//     -> SegmentStage   segments.cpp   SegmentSet   oriented line segments
//     -> ChainStage     chains.cpp     ChainSet     each segment's successors
//     -> QuadStage      quads.cpp      QuadSet      closed chains of four
//     -> DecodeStage    decode_stage.cpp  DecodeSet  refined corners, ids
//     -> ReconcileStage reconcile.cpp  std::vector<Detection>
//
// Every stage has resize(), called when a frame of a new size comes (buffers
// only grow, so later frames allocate nothing), and run(), which reads the
// previous stage's output and returns its own. Outputs stay valid until the
// stage runs again. detector.cpp strings them together and times them.
#pragma once

#include <zynqtag/detector.hpp>
#include <zynqtag/image.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <vector>

#include "detect/decode.hpp"
#include "detect/geometry.hpp"
#include "detect/workers.hpp"

namespace zt {
namespace detail {

constexpr uint32_t kNone = 0xFFFFFFFFu;
constexpr double kPi = 3.14159265358979323846;

inline double wrap_pi(double a) {
    while (a > kPi)
        a -= 2 * kPi;
    while (a <= -kPi)
        a += 2 * kPi;
    return a;
}

// A buffer of trivial elements, left uninitialized (the stages write before
// they read). Per-pixel buffers are sized with resize(); buffers whose need
// depends on the frame's content (edges, clustered pixels, segments, ...)
// with fit(), which makes room for twice the need, so frames up to twice as
// busy as the busiest so far allocate nothing.
template <class T>
class Buffer {
    static_assert(std::is_trivially_default_constructible<T>::value, "trivial elements only");

  public:
    void resize(size_t n) {
        if (n > cap_) {
            p_.reset(new T[n]);
            cap_ = n;
        }
    }
    // Room for n, discarding the contents when it grows.
    void fit(size_t n) {
        if (n > cap_)
            resize(2 * n);
    }
    // Room for n, keeping the first `used` elements when it grows.
    void fit_keep(size_t n, size_t used) {
        if (n <= cap_)
            return;
        std::unique_ptr<T[]> q(new T[2 * n]);
        std::copy(p_.get(), p_.get() + used, q.get());
        p_ = std::move(q);
        cap_ = 2 * n;
    }
    T& operator[](size_t i) { return p_[i]; }
    const T& operator[](size_t i) const { return p_[i]; }
    T* data() { return p_.get(); }
    const T* data() const { return p_.get(); }
    size_t capacity() const { return cap_; }
    size_t bytes() const { return cap_ * sizeof(T); }

  private:
    std::unique_ptr<T[]> p_;
    size_t cap_ = 0;
};

// What every stage may read of the frame.
struct FrameInput {
    int W = 0, H = 0;
    PlanesIn planes{};  // mag and theta (blur may be empty)
    GrayView img{};     // the gray frame, or the blurred plane: decoding, refinement
};

// Runs fn(i, worker) for i in [0, n), split into about ten blocks per thread.
template <class F>
void parallel_for(WorkerPool& pool, int n, F& fn) {
    if (n <= 0)
        return;
    struct Ctx {
        F* fn;
        int n, tasks;
    } ctx{&fn, n, std::min(n, pool.threads() * 10)};
    pool.run(
        ctx.tasks,
        [](void* c, int task, int worker) {
            auto* x = static_cast<Ctx*>(c);
            const int b = static_cast<int>(static_cast<long long>(x->n) * task / x->tasks);
            const int e = static_cast<int>(static_cast<long long>(x->n) * (task + 1) / x->tasks);
            for (int i = b; i < e; i++)
                (*x->fn)(i, worker);
        },
        &ctx);
}

// ------------------------------------------------------------------- edges

// The union-find forest, one node per pixel: the parents on their own (what
// every find walks, 4 bytes a pixel, so a cache line holds 16 neighbours) and
// the cluster statistics of the original's mergeEdges, read at roots only.
struct UfStats {
    uint32_t size;        // pixels; the parallel merge keeps two flags in the
                          // top bits (clusters.cpp: kShared, kTainted)
    int32_t tmin, tmax;   // theta span, binary angle, unwrapped; once the
                          // clusters are numbered, a root's tmin is its number
                          // and tmax kLabelled
    uint16_t mmin, mmax;  // magnitude span, Q9.4
};
constexpr int32_t kLabelled = INT32_MIN;

struct UfForest {
    uint32_t* parent = nullptr;
    UfStats* stats = nullptr;
};

// The edges of a frame in ascending weight: pixel * 4 + k, k the neighbour
// (0 right, 1 down, 2 down-right, 3 down-left). The edge pass also seeds the
// union-find node of every strong pixel in the cluster stage's forest.
struct EdgeList {
    const uint32_t* edge = nullptr;
    uint32_t count = 0;
    const uint32_t* code = nullptr;  // per pixel: 4 packed costs (0xFF none), kNone if weak
    UfForest forest;
    uint32_t strong = 0;  // pixels with a node
    // The edge pass's row bands: band b is rows [band_y[b], band_y[b + 1]),
    // with band_strong[b] strong pixels; its edges of weight c are
    // edge[bucket_start(b, c) .. bucket_end(b, c)) (a bucket's edges are in
    // scan order, so band by band).
    int bands = 1;
    int buckets = 0;  // edge_weight_scale + 1
    const int* band_y = nullptr;
    const uint32_t* band_strong = nullptr;
    const uint32_t* band_end = nullptr;  // [b * buckets + c]
    uint32_t bucket_end(int b, int c) const {
        return band_end[static_cast<size_t>(b) * buckets + c];
    }
    uint32_t bucket_start(int b, int c) const {
        if (b > 0)
            return bucket_end(b - 1, c);
        return c > 0 ? bucket_end(bands - 1, c - 1) : 0;
    }
};

class EdgeStage {
  public:
    EdgeStage(const DetectorParams& p, int bands);
    void resize(size_t pixels);
    // stage_ms[0]: the edge pass, [1]: the counting sort
    EdgeList run(const FrameInput& f, UfForest forest, WorkerPool& pool, double stage_ms[2]);
    size_t bytes() const { return code_.bytes() + edges_.bytes(); }

  private:
    void edges_band(const FrameInput& f, UfForest forest, int b);
    void scatter_band(const FrameInput& f, int b);
    int band_y0(int H, int b) const;

    int min_mag_, max_edge_cost_, scale_;
    // d * scale / max_edge_cost without a division (the A9 has no divider:
    // each was a libgcc call): (n * recip_) >> recip_shift_, exact for every
    // n = d * scale the edges can have (edges.cpp)
    uint64_t recip_ = 0;
    int recip_shift_ = 0;
    int bands_;
    std::vector<uint32_t> hist_;    // per band: counting-sort histogram, then offsets
    std::vector<uint32_t> strong_;  // per band: pixels with a node
    std::vector<int> band_y_;       // bands_ + 1 row starts
    Buffer<uint32_t> code_, edges_;
};

// ---------------------------------------------------------------- clusters

// Pixels grouped by cluster: cluster c's pixels are points[start[c] ..
// start[c + 1]), each (y << 16 | x), in scan order.
struct ClusterSet {
    const uint32_t* points = nullptr;
    const uint32_t* start = nullptr;
    int count = 0;
};

class ClusterStage {
  public:
    // bands: the edge stage's; stripes: the parallel merge's (a divisor of bands)
    ClusterStage(const DetectorParams& p, int bands, int stripes);
    void resize(size_t pixels);
    UfForest forest() { return {parent_.data(), stats_.data()}; }  // seeded by the edge stage
    // The original's mergeEdges over the edges in weight order; the same
    // merges for any number of threads.
    void merge(const FrameInput& f, const EdgeList& e, WorkerPool& pool);
    // Clusters of at least min_cluster_pixels.
    ClusterSet gather(const FrameInput& f, const EdgeList& e, WorkerPool& pool);
    size_t bytes() const {
        return parent_.bytes() + stats_.bytes() + count_.bytes() + start_.bytes() +
               tmp_xy_.bytes() + tmp_lab_.bytes() + points_.bytes() + deferred_buf_.bytes();
    }

  private:
    bool join(uint32_t* parent, UfStats* nd, uint32_t ra, uint32_t rb, uint32_t sa, uint32_t sb,
              uint32_t flags) const;
    bool merge_parallel(const FrameInput& f, const EdgeList& el, WorkerPool& pool);
    void merge_stripe(const EdgeList& el, int W, int per, int s, int c, const int64_t off[4]);
    void merge_serial(const EdgeList& el, const uint32_t* e, uint32_t n, uint32_t p_end,
                      const int64_t off[4]);
    void gather_band(const FrameInput& f, const EdgeList& el, int b);
    uint32_t label(UfStats* nd, uint32_t r, uint32_t& ncl);
    void starts(uint32_t ncl);

    long long theta_thresh_, mag_thresh_;
    int min_pixels_, min_mag_;
    int stripes_;
    std::vector<uint32_t> deferred_;   // per stripe and bucket: edges deferred
    std::vector<uint32_t> band_kept_;  // per band: pixels gathered
    Buffer<uint32_t> deferred_buf_;    // a stripe's deferred edges at its edges' offset
    Buffer<uint32_t> parent_;
    Buffer<UfStats> stats_;
    Buffer<uint32_t> count_, start_, tmp_xy_, tmp_lab_, points_;
};

// ---------------------------------------------------------------- segments

struct Segment {
    Vec2 p0, p1;   // p0 -> p1: the gradient (dark to light) points to its left
                   // in image coordinates, i.e. along (-dy, dx)
    double theta;  // direction of p0 -> p1, radians (-pi, pi]
    double length;
};

struct SegmentSet {
    const Segment* seg = nullptr;
    int count = 0;
};

class SegmentStage {
  public:
    explicit SegmentStage(const DetectorParams& p);
    SegmentSet run(const FrameInput& f, const ClusterSet& c, WorkerPool& pool);
    size_t bytes() const { return fits_.bytes() + segs_.bytes(); }

  private:
    struct Fit {
        Segment seg;
        bool valid;
    };
    bool fit(const FrameInput& f, const ClusterSet& c, int i, Segment& s) const;

    double min_length_;
    Buffer<Fit> fits_;
    Buffer<Segment> segs_;
};

// ------------------------------------------------------------------ chains

// Successors of each segment, per polarity of the loop it may close
// ([0]: dark inside, turning one way; [1]: light inside, the other way):
// child[links[i].begin[pol] .. + links[i].count[pol]).
struct SegmentLinks {
    uint32_t begin[2];
    uint32_t count[2];
};

struct ChainSet {
    const SegmentLinks* links = nullptr;
    const uint32_t* child = nullptr;
    int dropped = 0;  // links beyond the cap
    bool has_child(int i, int pol, uint32_t j) const {
        const SegmentLinks& l = links[i];
        for (uint32_t k = 0; k < l.count[pol]; k++)
            if (child[l.begin[pol] + k] == j)
                return true;
        return false;
    }
};

class ChainStage {
  public:
    ChainStage(const DetectorParams& p, const bool need_pol[2]);
    void resize(int W, int H);
    ChainSet run(const FrameInput& f, const SegmentSet& s);
    size_t bytes() const {
        return (gcount_.capacity() + gstart_.capacity()) * sizeof(uint32_t) + gids_.bytes() +
               links_.bytes() + child_.bytes();
    }

  private:
    double radius_frac_, radius_px_;
    bool need_pol_[2];
    int gw_ = 0, gh_ = 0;
    std::vector<uint32_t> gcount_, gstart_;  // grid of segment starts
    Buffer<uint32_t> gids_;
    Buffer<SegmentLinks> links_;
    Buffer<uint32_t> child_;
};

// ------------------------------------------------------------------- quads

struct Quad {
    Vec2 p[4];          // counter-clockwise on the image (see decode.hpp)
    bool light_inside;  // white quad on a dark surround (reversed border)
};

struct QuadSet {
    Quad* quad = nullptr;  // the decode stage refines the corners in place
    int count = 0;
    int dropped = 0;  // quads beyond the cap
};

class QuadStage {
  public:
    QuadStage(const DetectorParams& p, const bool need_pol[2]);
    void resize(size_t pixels);
    QuadSet run(const SegmentSet& s, const ChainSet& c);
    size_t max_quads() const { return max_quads_; }
    size_t bytes() const { return quads_.bytes(); }

  private:
    bool make_quad(const Segment* const path[4], int pol, Quad& q) const;

    double min_edge_, max_aspect_;
    bool need_pol_[2];
    Buffer<Quad> quads_;
    size_t max_quads_ = 0;
};

// ------------------------------------------------------------------ decode

// Per quad and family: the decoded tag, if any (results[quad * families + f]).
struct DecodeSet {
    const QuadResult* result = nullptr;
    int quads = 0;
    int families = 0;
};

class DecodeStage {
  public:
    DecodeStage(const DetectorParams& p, const std::vector<TagFamily>& fams, int threads);
    // coarse_first: decode the fitted corners first (small quads: after one
    // refinement pass) and refine fully only the quads that come near a code
    DecodeSet run(const FrameInput& f, const QuadSet& q, WorkerPool& pool, bool coarse_first);
    size_t bytes() const { return results_.capacity() * sizeof(QuadResult); }

  private:
    void decode_quad(const FrameInput& f, Quad& q, QuadResult* res, bool coarse_first, int worker);
    // whether a family of the polarity decodes the corners c or comes within
    // kCoarseSlack bits more than it corrects
    bool near_a_code(const FrameInput& f, const Vec2 c[4], bool light_inside, int worker);
    // whether a bit cell of a family of the polarity is below kCoarseMinCellPx
    bool small_cells(double min_side, bool light_inside) const;

    bool refine_;
    double sharpening_;
    const std::vector<TagFamily>* fams_;
    std::vector<FamilyDecoder> decoders_;
    std::vector<DecodeScratch> scratch_;  // per worker
    std::vector<QuadResult> results_;
};

// --------------------------------------------------------------- reconcile

class ReconcileStage {
  public:
    ReconcileStage(const DetectorParams& p, const std::vector<TagFamily>& fams);
    const std::vector<Detection>& run(const DecodeSet& d);
    size_t bytes() const { return dets_.capacity() * sizeof(Detection); }

  private:
    double min_margin_;
    const std::vector<TagFamily>* fams_;
    std::vector<Detection> dets_;
};

}  // namespace detail
}  // namespace zt
