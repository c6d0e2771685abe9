// The detector: steps 3 to 9 of the original AprilTag algorithm on zynqtag's
// magnitude and theta planes. See detector.hpp for the stages and
// docs/detector.md for the parameters and their fixed-point translation.
//
// Memory: every buffer is sized from the frame size (worst case: every pixel
// active) when a frame of a new size arrives, so detection of further frames
// of that size allocates nothing. Counts that have no size-derived bound
// (chain children, quads) are capped; DetectorStats says when a cap was hit.
#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <type_traits>

#include "detect/decode.hpp"
#include "detect/geometry.hpp"
#include "detect/workers.hpp"

namespace zt {

const char* const DetectorStats::kStageNames[DetectorStats::kStages] = {
    "planes",   "edges",  "sort",  "unionfind", "clusters",
    "segments", "chains", "quads", "decode",    "reconcile"};

namespace {

using detail::Vec2;

enum Stage {
    kPlanes,
    kEdges,
    kSort,
    kUnionFind,
    kClusters,
    kSegments,
    kChains,
    kQuads,
    kDecode,
    kReconcile
};

constexpr uint32_t kNone = 0xFFFFFFFFu;
constexpr double kPi = 3.14159265358979323846;
constexpr int kGridCell = 8;  // chain search grid, pixels

// One union-find node per pixel (flat, interleaved, as apriltag 3's
// unionfind.h) with the cluster statistics of the original's mergeEdges.
struct Node {
    uint32_t parent;
    uint32_t size;
    int32_t tmin, tmax;   // theta span, binary angle, unwrapped
    uint16_t mmin, mmax;  // magnitude span, Q9.4
    uint32_t label;       // cluster number once clustered, else kNone
};

struct Segment {
    Vec2 p0, p1;   // p0 -> p1: the gradient (dark to light) points to its left
                   // in image coordinates, i.e. along (-dy, dx)
    double theta;  // direction of p0 -> p1, radians (-pi, pi]
    double length;
    uint32_t child_begin[2];
    uint32_t child_count[2];  // [0]: dark-inside turns, [1]: light-inside turns
};

struct SegFit {
    Segment seg;
    bool valid;
};

struct Quad {
    Vec2 p[4];          // counter-clockwise on the image (see decode.hpp)
    bool light_inside;  // white quad on a dark surround (reversed border)
};

// A frame-size buffer of trivial elements, left uninitialized: the stages
// write before they read, so the first frame pays page faults only for the
// memory it touches, not for zero-filling the worst case (~30 MB at 640x480).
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
    T& operator[](size_t i) { return p_[i]; }
    const T& operator[](size_t i) const { return p_[i]; }
    T* data() { return p_.get(); }

  private:
    std::unique_ptr<T[]> p_;
    size_t cap_ = 0;
};

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

inline double wrap_pi(double a) {
    while (a > kPi)
        a -= 2 * kPi;
    while (a <= -kPi)
        a += 2 * kPi;
    return a;
}

inline uint32_t find_root(Node* nodes, uint32_t i) {
    // path halving
    while (nodes[i].parent != i) {
        const uint32_t gp = nodes[nodes[i].parent].parent;
        nodes[i].parent = gp;
        i = gp;
    }
    return i;
}

}  // namespace

struct Detector::Impl {
    DetectorParams p;
    std::vector<TagFamily> fams;
    std::vector<detail::FamilyDecoder> decoders;
    bool need_pol[2] = {false, false};  // [light_inside]
    detail::WorkerPool pool;
    std::vector<CpuPlanes> cpu;  // one per worker
    int planes_w = 0, planes_h = 0;
    zt_blur_coefs coefs{};

    // frame-size state
    int W = 0, H = 0;
    PlaneSet planes;
    Buffer<uint32_t> code;       // per pixel: 4 packed edge costs, 0xFF = none
    std::vector<uint32_t> hist;  // per band: counting-sort histogram
    Buffer<uint32_t> edges;      // sorted edges: pixel * 4 + neighbour
    Buffer<Node> nodes;
    Buffer<uint32_t> ccount, cstart;  // per cluster
    Buffer<uint32_t> tmp_xy, tmp_lab, points;
    Buffer<SegFit> fits;
    Buffer<Segment> segs;
    std::vector<uint32_t> gcount, gstart;
    Buffer<uint32_t> gids;  // chain grid
    Buffer<uint32_t> children;
    std::vector<Quad> quads;
    std::vector<detail::QuadResult> results;  // per quad x family
    std::vector<Detection> dets;
    std::vector<detail::DecodeScratch> scratch;  // per worker
    Image<uint8_t> dbg_edges, dbg_clusters, dbg_segments, dbg_quads;

    size_t max_children = 0, max_quads = 0;
    int bands = 1;
    int nclusters = 0;
    DetectorStats stats;

    // per-frame inputs for the tasks
    PlanesIn in{};
    GrayView img{};
    const GrayView* gray_in = nullptr;

    Impl(const std::vector<std::string>& names, const DetectorParams& params)
        : p(params), pool(std::max(1, params.threads)) {
        check_params();
        if (names.empty())
            throw InvalidArgument("Detector: no tag family given");
        for (const std::string& n : names) {
            bool dup = false;
            for (const TagFamily& f : fams)
                dup |= f.name == n;
            if (!dup)
                fams.push_back(load_family(n));
        }
        decoders.reserve(fams.size());
        int maxw = 0;
        for (const TagFamily& f : fams) {
            decoders.emplace_back(
                f, detail::FamilyDecoder::safe_hamming(f, p.max_hamming, p.max_false_accept));
            need_pol[f.reversed_border ? 1 : 0] = true;
            maxw = std::max(maxw, f.total_width);
        }
        coefs = blur_coefs_for_sigma(p.sigma);
        cpu.resize(pool.threads());
        scratch.resize(pool.threads());
        for (detail::DecodeScratch& s : scratch)
            s.resize(maxw);
        bands = pool.threads() == 1 ? 1 : pool.threads() * 8;
        hist.resize(static_cast<size_t>(bands) * (p.edge_weight_scale + 1));
    }

    void check_params() const {
        auto bad = [](const std::string& what) {
            throw InvalidArgument("DetectorParams: " + what);
        };
        if (!(p.sigma >= 0 && p.sigma <= 2))
            bad("sigma must be within 0..2");
        if (p.min_mag < 1 || p.min_mag > static_cast<int>(ZT_MAG_MAX))
            bad("min_mag must be 1..5770");
        if (p.max_edge_cost < 1 || p.max_edge_cost > 32768)
            bad("max_edge_cost must be 1..32768");
        if (p.edge_weight_scale < 1 || p.edge_weight_scale > 254)
            bad("edge_weight_scale must be 1..254");
        if (p.theta_thresh < 0 || p.mag_thresh < 0)
            bad("theta_thresh and mag_thresh must be >= 0");
        if (p.min_cluster_pixels < 2)
            bad("min_cluster_pixels must be >= 2");
        if (!(p.min_segment_length >= 0) || !(p.chain_radius_frac >= 0) ||
            !(p.chain_radius_px >= 0))
            bad("segment lengths and chain radii must be >= 0");
        if (!(p.min_quad_edge >= 0) || !(p.max_aspect >= 1))
            bad("min_quad_edge >= 0, max_aspect >= 1");
        if (p.max_hamming < 0 || p.max_hamming > 3)
            bad("max_hamming must be 0..3");
        if (!(p.max_false_accept >= 0 && p.max_false_accept <= 1))
            bad("max_false_accept must be 0..1");
        if (!(p.decode_sharpening >= 0 && p.decode_sharpening <= 2))
            bad("decode_sharpening must be 0..2");
        if (p.threads < 1 || p.threads > 64)
            bad("threads must be 1..64");
    }

    void setup(int w, int h) {
        if (w == W && h == H)
            return;
        W = w;
        H = h;
        const size_t n = static_cast<size_t>(w) * h;
        code.resize(n);
        edges.resize(4 * n);
        nodes.resize(n);
        const size_t maxcl = n / p.min_cluster_pixels + 1;
        ccount.resize(maxcl);
        cstart.resize(maxcl + 1);
        tmp_xy.resize(n);
        tmp_lab.resize(n);
        points.resize(n);
        fits.resize(maxcl);
        segs.resize(maxcl);
        const size_t gw = (w + kGridCell - 1) / kGridCell, gh = (h + kGridCell - 1) / kGridCell;
        gcount.resize(gw * gh);
        gstart.resize(gw * gh + 1);
        gids.resize(maxcl);
        max_children = 8 * maxcl;
        children.resize(max_children);
        max_quads = std::max<size_t>(1024, n / 64);
        quads.resize(max_quads);
        results.resize(max_quads * fams.size());
        dets.reserve(max_quads * fams.size());
        if (p.debug) {
            dbg_edges.resize(w, h);
            dbg_clusters.resize(w, h);
            dbg_segments.resize(w, h);
            dbg_quads.resize(w, h);
        }
    }

    // ---------------------------------------------------------------- planes

    struct PlanesTask {
        Impl* self;
        const GrayView* gray;
        int tasks;
    };

    void compute_planes(const GrayView& gray) {
        planes.resize(gray.width, gray.height);
        const PlanesOut out = planes.out();
        check_planes_args(gray, out);
        if (gray.width != planes_w || gray.height != planes_h) {
            // every worker's CpuPlanes sizes its scratch lines now, whichever
            // tasks it takes later, so later frames of this size allocate nothing
            for (CpuPlanes& c : cpu)
                c.compute_rows(gray, coefs, out, 0, 1);
            planes_w = gray.width;
            planes_h = gray.height;
        }
        if (pool.threads() == 1) {
            cpu[0].compute_rows(gray, coefs, out, 0, gray.height);
            return;
        }
        PlanesTask t{this, &gray, pool.threads() * 4};
        pool.run(
            t.tasks,
            [](void* ctx, int task, int worker) {
                auto* pt = static_cast<PlanesTask*>(ctx);
                const int h = pt->gray->height;
                const int y0 = static_cast<int>(static_cast<long long>(h) * task / pt->tasks);
                const int y1 = static_cast<int>(static_cast<long long>(h) * (task + 1) / pt->tasks);
                pt->self->cpu[worker].compute_rows(*pt->gray, pt->self->coefs,
                                                   pt->self->planes.out(), y0, y1);
            },
            &t);
    }

    // ----------------------------------------------------------------- edges

    // Rows of band b: [band_y0(b), band_y0(b + 1)).
    int band_y0(int b) const { return static_cast<int>(static_cast<long long>(H) * b / bands); }

    // Pass 1 over one band: each active pixel's node, its four edge costs
    // (to the right, down, down-right and down-left neighbours, as the
    // original's calcEdges) and the band's cost histogram.
    void edges_band(int b) {
        const int S = p.edge_weight_scale;
        uint32_t* hb = &hist[static_cast<size_t>(b) * (S + 1)];
        std::fill(hb, hb + S + 1, 0u);
        const int min_mag = p.min_mag;
        const int maxc = p.max_edge_cost;
        const int dx[4] = {1, 0, 1, -1};
        const int dy[4] = {0, 1, 1, 1};
        for (int y = band_y0(b); y < band_y0(b + 1); y++) {
            const uint16_t* m = in.mag.row(y);
            const uint16_t* t = in.theta.row(y);
            uint32_t* c = &code[static_cast<size_t>(y) * W];
            Node* nd = &nodes[static_cast<size_t>(y) * W];
            for (int x = 0; x < W; x++) {
                if (m[x] < min_mag) {
                    c[x] = kNone;
                    continue;
                }
                const uint32_t idx = static_cast<uint32_t>(y) * W + x;
                nd[x] = Node{idx, 1, t[x], t[x], m[x], m[x], kNone};
                uint32_t packed = kNone;
                for (int k = 0; k < 4; k++) {
                    const int nx = x + dx[k], ny = y + dy[k];
                    if (nx < 0 || nx >= W || ny >= H)
                        continue;
                    if (in.mag.at(nx, ny) < min_mag)
                        continue;
                    const int d = std::abs(static_cast<int>(
                        static_cast<int16_t>(static_cast<uint16_t>(in.theta.at(nx, ny) - t[x]))));
                    if (d > maxc)
                        continue;
                    // original: (int)(thetaErr / maxEdgeCost * WEIGHT_SCALE)
                    const uint32_t cost = static_cast<uint32_t>(d * S / maxc);
                    packed &= ~(0xFFu << (8 * k));
                    packed |= cost << (8 * k);
                    hb[cost]++;
                }
                c[x] = packed;
            }
        }
    }

    // Pass 2 over one band: scatter the band's edges into their buckets at
    // the offsets the histograms give, in scan order, so the sorted list is
    // the same for any number of bands.
    void scatter_band(int b) {
        const int S = p.edge_weight_scale;
        uint32_t* pos = &hist[static_cast<size_t>(b) * (S + 1)];  // now offsets
        for (int y = band_y0(b); y < band_y0(b + 1); y++) {
            const uint32_t* c = &code[static_cast<size_t>(y) * W];
            for (int x = 0; x < W; x++) {
                const uint32_t packed = c[x];
                if (packed == kNone)
                    continue;
                const uint32_t idx = static_cast<uint32_t>(y) * W + x;
                for (int k = 0; k < 4; k++) {
                    const uint32_t cost = (packed >> (8 * k)) & 0xFFu;
                    if (cost == 0xFFu)
                        continue;
                    edges[pos[cost]++] = idx * 4 + k;
                }
            }
        }
    }

    uint32_t build_edges() {
        struct Ctx {
            Impl* self;
            bool scatter;
        } ctx{this, false};
        auto fn = [](void* c, int task, int) {
            auto* x = static_cast<Ctx*>(c);
            if (x->scatter)
                x->self->scatter_band(task);
            else
                x->self->edges_band(task);
        };
        Clock::time_point t0 = Clock::now();
        pool.run(bands, fn, &ctx);
        stats.stage_ms[kEdges] = ms_since(t0);
        t0 = Clock::now();
        // histograms to per-band offsets: bucket by bucket, band by band
        const int S = p.edge_weight_scale;
        uint32_t total = 0;
        for (int c = 0; c <= S; c++) {
            for (int b = 0; b < bands; b++) {
                uint32_t& h = hist[static_cast<size_t>(b) * (S + 1) + c];
                const uint32_t n = h;
                h = total;
                total += n;
            }
        }
        ctx.scatter = true;
        pool.run(bands, fn, &ctx);
        stats.stage_ms[kSort] = ms_since(t0);
        return total;
    }

    // ------------------------------------------------------------ union-find

    // The original's mergeEdges: join two clusters only while the spreads of
    // theta and magnitude of the union stay within the smaller spread plus a
    // bound that shrinks with the size of the union. Compared by
    // multiplication instead of division, so exact in integers.
    void union_find(uint32_t nedges) {
        Node* nd = nodes.data();
        const int64_t kt = p.theta_thresh, km = p.mag_thresh;
        const int64_t off[4] = {1, W, W + 1, W - 1};
        for (uint32_t e = 0; e < nedges; e++) {
            const uint32_t a = edges[e] >> 2;
            const uint32_t b = static_cast<uint32_t>(a + off[edges[e] & 3]);
            uint32_t ra = find_root(nd, a), rb = find_root(nd, b);
            if (ra == rb)
                continue;
            const Node& A = nd[ra];
            const Node& B = nd[rb];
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
            Node& R = nd[ra];
            nd[rb].parent = ra;
            R.size = static_cast<uint32_t>(sz);
            // keep the span near [0, 2 pi) so it never drifts
            const int32_t keep = (tmin >= 65536 || tmin < -65536) ? (tmin / 65536) * 65536 : 0;
            R.tmin = tmin - keep;
            R.tmax = tmax - keep;
            R.mmin = mmin;
            R.mmax = mmax;
        }
    }

    // -------------------------------------------------------------- clusters

    void gather_clusters() {
        Node* nd = nodes.data();
        const uint32_t minpix = static_cast<uint32_t>(p.min_cluster_pixels);
        uint32_t k = 0;
        uint32_t ncl = 0;
        for (int y = 0; y < H; y++) {
            const uint16_t* m = in.mag.row(y);
            for (int x = 0; x < W; x++) {
                if (m[x] < p.min_mag)
                    continue;
                const uint32_t r = find_root(nd, static_cast<uint32_t>(y) * W + x);
                if (nd[r].size < minpix)
                    continue;
                uint32_t lab = nd[r].label;
                if (lab == kNone) {
                    lab = nd[r].label = ncl++;
                    ccount[lab] = 0;
                }
                ccount[lab]++;
                tmp_xy[k] = static_cast<uint32_t>(y) << 16 | static_cast<uint32_t>(x);
                tmp_lab[k] = lab;
                k++;
            }
        }
        uint32_t s = 0;
        for (uint32_t c = 0; c < ncl; c++) {
            cstart[c] = s;
            s += ccount[c];
            ccount[c] = cstart[c];  // fill pointer
        }
        cstart[ncl] = s;
        for (uint32_t i = 0; i < k; i++)
            points[ccount[tmp_lab[i]]++] = tmp_xy[i];
        nclusters = static_cast<int>(ncl);
    }

    // -------------------------------------------------------------- segments

    // The original's lsqFitXYW: a line fitted to the cluster's pixels weighted
    // by magnitude, its extent from the projections, its direction chosen by
    // a magnitude-weighted vote so the gradient points to its left.
    void fit_cluster(int c) {
        SegFit& out = fits[c];
        out.valid = false;
        const uint32_t b = cstart[c], e = cstart[c + 1];
        detail::LineFit fit;
        for (uint32_t i = b; i < e; i++) {
            const int x = points[i] & 0xFFFF, y = points[i] >> 16;
            fit.add(x + 0.5, y + 0.5, in.mag.at(x, y));
        }
        double mx, my, dx, dy;
        if (!fit.solve(mx, my, dx, dy))
            return;
        double tmin = 1e30, tmax = -1e30;
        for (uint32_t i = b; i < e; i++) {
            const int x = points[i] & 0xFFFF, y = points[i] >> 16;
            const double t = (x + 0.5 - mx) * dx + (y + 0.5 - my) * dy;
            tmin = std::min(tmin, t);
            tmax = std::max(tmax, t);
        }
        const double len = tmax - tmin;
        if (!(len >= p.min_segment_length) || len <= 0)
            return;
        const uint16_t tb = static_cast<uint16_t>(
            static_cast<int32_t>(std::lround(std::atan2(dy, dx) * (32768.0 / kPi))));
        double flip = 0, noflip = 0;
        for (uint32_t i = b; i < e; i++) {
            const int x = points[i] & 0xFFFF, y = points[i] >> 16;
            const int16_t err = static_cast<int16_t>(static_cast<uint16_t>(in.theta.at(x, y) - tb));
            // the gradient should be +pi/2 from the direction
            if (err > 0)
                noflip += in.mag.at(x, y);
            else
                flip += in.mag.at(x, y);
        }
        if (flip > noflip) {
            dx = -dx;
            dy = -dy;
            const double t = tmin;
            tmin = -tmax;
            tmax = -t;
        }
        Segment& s = out.seg;
        s.p0 = {mx + tmin * dx, my + tmin * dy};
        s.p1 = {mx + tmax * dx, my + tmax * dy};
        s.theta = std::atan2(dy, dx);
        s.length = len;
        s.child_begin[0] = s.child_begin[1] = 0;
        s.child_count[0] = s.child_count[1] = 0;
        out.valid = true;
    }

    int fit_segments() {
        struct Ctx {
            Impl* self;
            int tasks;
        } ctx{this, std::min(nclusters, pool.threads() * 10)};
        if (nclusters > 0) {
            pool.run(
                ctx.tasks,
                [](void* c, int task, int) {
                    auto* x = static_cast<Ctx*>(c);
                    const int n = x->self->nclusters;
                    const int b = static_cast<int>(static_cast<long long>(n) * task / x->tasks);
                    const int e =
                        static_cast<int>(static_cast<long long>(n) * (task + 1) / x->tasks);
                    for (int i = b; i < e; i++)
                        x->self->fit_cluster(i);
                },
                &ctx);
        }
        int ns = 0;
        for (int c = 0; c < nclusters; c++)
            if (fits[c].valid)
                segs[ns++] = fits[c].seg;
        return ns;
    }

    // ---------------------------------------------------------------- chains

    // Children of each segment: segments that start near its end and turn the
    // right way, their lines meeting within a parent's length of both ends
    // (the original's step six). A grid of segment starts replaces all pairs.
    void chain(int ns) {
        const int gw = (W + kGridCell - 1) / kGridCell, gh = (H + kGridCell - 1) / kGridCell;
        std::fill(gcount.begin(), gcount.begin() + static_cast<size_t>(gw) * gh, 0u);
        auto cell_of = [&](const Vec2& q, int& cx, int& cy) {
            cx = std::clamp(static_cast<int>(std::floor(q.x / kGridCell)), 0, gw - 1);
            cy = std::clamp(static_cast<int>(std::floor(q.y / kGridCell)), 0, gh - 1);
        };
        for (int i = 0; i < ns; i++) {
            int cx, cy;
            cell_of(segs[i].p0, cx, cy);
            gcount[static_cast<size_t>(cy) * gw + cx]++;
        }
        uint32_t s = 0;
        for (size_t c = 0; c < static_cast<size_t>(gw) * gh; c++) {
            gstart[c] = s;
            s += gcount[c];
            gcount[c] = gstart[c];
        }
        gstart[static_cast<size_t>(gw) * gh] = s;
        for (int i = 0; i < ns; i++) {
            int cx, cy;
            cell_of(segs[i].p0, cx, cy);
            gids[gcount[static_cast<size_t>(cy) * gw + cx]++] = static_cast<uint32_t>(i);
        }
        size_t nch = 0;
        stats_children_dropped = 0;
        for (int i = 0; i < ns; i++) {
            Segment& par = segs[i];
            const double r = p.chain_radius_frac * par.length + p.chain_radius_px;
            const int x0 =
                std::clamp(static_cast<int>(std::floor((par.p1.x - r) / kGridCell)), 0, gw - 1);
            const int x1 =
                std::clamp(static_cast<int>(std::floor((par.p1.x + r) / kGridCell)), 0, gw - 1);
            const int y0 =
                std::clamp(static_cast<int>(std::floor((par.p1.y - r) / kGridCell)), 0, gh - 1);
            const int y1 =
                std::clamp(static_cast<int>(std::floor((par.p1.y + r) / kGridCell)), 0, gh - 1);
            for (int pol = 0; pol < 2; pol++) {
                par.child_begin[pol] = static_cast<uint32_t>(nch);
                par.child_count[pol] = 0;
                if (!need_pol[pol])
                    continue;
                for (int cy = y0; cy <= y1; cy++) {
                    for (int cx = x0; cx <= x1; cx++) {
                        const size_t cell = static_cast<size_t>(cy) * gw + cx;
                        for (uint32_t k = gstart[cell]; k < gstart[cell + 1]; k++) {
                            const uint32_t j = gids[k];
                            if (j == static_cast<uint32_t>(i))
                                continue;
                            const Segment& ch = segs[j];
                            if (detail::dist(ch.p0, par.p1) > r)
                                continue;
                            const double turn = wrap_pi(ch.theta - par.theta);
                            if (pol == 0 ? turn >= 0 : turn <= 0)
                                continue;
                            Vec2 q;
                            if (!detail::intersect(par.p0, par.p1, ch.p0, ch.p1, q))
                                continue;
                            if (std::max(detail::dist(q, par.p1), detail::dist(q, ch.p0)) >
                                par.length)
                                continue;
                            if (nch >= max_children) {
                                stats_children_dropped++;
                                continue;
                            }
                            children[nch++] = j;
                            par.child_count[pol]++;
                        }
                    }
                }
            }
        }
    }
    int stats_children_dropped = 0;

    // ----------------------------------------------------------------- quads

    bool has_child(const Segment& s, int pol, uint32_t j) const {
        for (uint32_t k = 0; k < s.child_count[pol]; k++)
            if (children[s.child_begin[pol] + k] == j)
                return true;
        return false;
    }

    // The original's Quad::search: closed chains of four; the first segment
    // has the largest theta so each loop is found once; corners from the
    // lines' intersections; winding, size and aspect checks.
    int find_quads(int ns) {
        size_t nq = 0;
        for (int i = 0; i < ns; i++) {
            for (int pol = 0; pol < 2; pol++) {
                if (!need_pol[pol])
                    continue;
                const Segment& s0 = segs[i];
                const uint32_t* c0 = &children[s0.child_begin[pol]];
                for (uint32_t a = 0; a < s0.child_count[pol]; a++) {
                    const uint32_t j1 = c0[a];
                    const Segment& s1 = segs[j1];
                    if (s1.theta > s0.theta)
                        continue;
                    const uint32_t* c1 = &children[s1.child_begin[pol]];
                    for (uint32_t b = 0; b < s1.child_count[pol]; b++) {
                        const uint32_t j2 = c1[b];
                        const Segment& s2 = segs[j2];
                        if (j2 == static_cast<uint32_t>(i) || s2.theta > s0.theta)
                            continue;
                        const uint32_t* c2 = &children[s2.child_begin[pol]];
                        for (uint32_t c = 0; c < s2.child_count[pol]; c++) {
                            const uint32_t j3 = c2[c];
                            const Segment& s3 = segs[j3];
                            if (j3 == static_cast<uint32_t>(i) || j3 == j1 || s3.theta > s0.theta)
                                continue;
                            if (!has_child(s3, pol, static_cast<uint32_t>(i)))
                                continue;
                            if (nq >= max_quads) {
                                stats_quads_dropped++;
                                continue;
                            }
                            const Segment* path[4] = {&s0, &s1, &s2, &s3};
                            if (make_quad(path, pol, quads[nq]))
                                nq++;
                        }
                    }
                }
            }
        }
        return static_cast<int>(nq);
    }
    int stats_quads_dropped = 0;

    bool make_quad(const Segment* const path[4], int pol, Quad& q) const {
        Vec2 c[4];
        for (int k = 0; k < 4; k++) {
            const Segment& a = *path[k];
            const Segment& b = *path[(k + 1) & 3];
            if (!detail::intersect(a.p0, a.p1, b.p0, b.p1, c[k]))
                return false;
        }
        double tt = 0;
        double t[4];
        for (int k = 0; k < 4; k++) {
            const Vec2& u = c[k];
            const Vec2& v = c[(k + 1) & 3];
            t[k] = std::atan2(v.y - u.y, v.x - u.x);
        }
        for (int k = 0; k < 4; k++)
            tt += wrap_pi(t[(k + 1) & 3] - t[k]);
        // -2 pi for a dark-inside loop, +2 pi for light-inside (loose, as the original)
        if (pol == 0 ? (tt < -7 || tt > -5) : (tt > 7 || tt < 5))
            return false;
        const double d[6] = {detail::dist(c[0], c[1]), detail::dist(c[1], c[2]),
                             detail::dist(c[2], c[3]), detail::dist(c[3], c[0]),
                             detail::dist(c[0], c[2]), detail::dist(c[1], c[3])};
        for (double v : d)
            if (v < p.min_quad_edge)
                return false;
        const double dmax = std::max(std::max(d[0], d[1]), std::max(d[2], d[3]));
        const double dmin = std::min(std::min(d[0], d[1]), std::min(d[2], d[3]));
        if (dmax > dmin * p.max_aspect)
            return false;
        // counter-clockwise on the image, from the top-left-most corner of the
        // chain: dark-inside chains already are; light-inside ones are reversed
        q.light_inside = pol == 1;
        if (pol == 0) {
            for (int k = 0; k < 4; k++)
                q.p[k] = c[k];
        } else {
            for (int k = 0; k < 4; k++)
                q.p[k] = c[(4 - k) & 3];
        }
        return true;
    }

    // ---------------------------------------------------------------- decode

    void quad_task(int qi, int worker) {
        Quad& q = quads[qi];
        const int nf = static_cast<int>(fams.size());
        detail::QuadResult* res = &results[static_cast<size_t>(qi) * nf];
        for (int f = 0; f < nf; f++)
            res[f].valid = false;
        Vec2 c[4];
        for (int k = 0; k < 4; k++)
            c[k] = q.p[k];
        if (p.refine_edges)
            detail::refine_quad(img, c, q.light_inside);
        for (int k = 0; k < 4; k++)
            q.p[k] = c[k];
        for (int f = 0; f < nf; f++) {
            if (fams[f].reversed_border != q.light_inside)
                continue;
            decoders[f].decode(img, c, p.decode_sharpening, scratch[worker], res[f]);
        }
    }

    void decode_quads(int nq) {
        struct Ctx {
            Impl* self;
            int nq, tasks;
        } ctx{this, nq, std::min(nq, pool.threads() * 10)};
        if (nq == 0)
            return;
        pool.run(
            ctx.tasks,
            [](void* cx, int task, int worker) {
                auto* x = static_cast<Ctx*>(cx);
                const int b = static_cast<int>(static_cast<long long>(x->nq) * task / x->tasks);
                const int e =
                    static_cast<int>(static_cast<long long>(x->nq) * (task + 1) / x->tasks);
                for (int i = b; i < e; i++)
                    x->self->quad_task(i, worker);
            },
            &ctx);
    }

    // ------------------------------------------------------------- reconcile

    // The original's step nine, with the decision margin instead of the
    // observed perimeter as the tie-break: of two overlapping detections,
    // keep the one with fewer corrected bits, then the larger margin. As in
    // apriltag 3, detections of any family and id conflict when they overlap
    // (one quad decoded as tag36h11 with 0 errors and as tag16h5 with 2 is
    // one tag36h11).
    void reconcile(int nq) {
        dets.clear();
        const int nf = static_cast<int>(fams.size());
        for (int qi = 0; qi < nq; qi++) {
            for (int f = 0; f < nf; f++) {
                const detail::QuadResult& r = results[static_cast<size_t>(qi) * nf + f];
                if (!r.valid || r.margin < p.min_margin)
                    continue;
                Detection d;
                d.family = fams[f].name.c_str();
                d.id = r.id;
                d.hamming = r.hamming;
                d.margin = static_cast<float>(r.margin);
                std::memcpy(d.H, r.H, sizeof d.H);
                for (int k = 0; k < 4; k++) {
                    d.corners[k][0] = r.corners[k].x;
                    d.corners[k][1] = r.corners[k].y;
                }
                d.center[0] = r.center.x;
                d.center[1] = r.center.y;
                double per = 0;
                for (int k = 0; k < 4; k++)
                    per += detail::dist(r.corners[k], r.corners[(k + 1) & 3]);
                const double radius = per / 16;
                bool fresh = true;
                for (Detection& o : dets) {
                    const double dd =
                        std::hypot(o.center[0] - d.center[0], o.center[1] - d.center[1]);
                    if (dd >= radius)
                        continue;
                    fresh = false;
                    if (d.hamming < o.hamming || (d.hamming == o.hamming && d.margin > o.margin))
                        o = d;
                    break;
                }
                if (fresh)
                    dets.push_back(d);
            }
        }
    }

    // ----------------------------------------------------------------- debug

    void draw_debug(uint32_t nedges, int ns, int nq) {
        (void)nedges;
        std::memset(dbg_edges.data(), 0, dbg_edges.bytes());
        std::memset(dbg_clusters.data(), 0, dbg_clusters.bytes());
        for (int y = 0; y < H; y++) {
            for (int x = 0; x < W; x++) {
                const uint32_t c = code[static_cast<size_t>(y) * W + x];
                if (c != kNone)
                    dbg_edges.view().at(x, y) = (c & 0xFFu) == 0xFFu ? 96 : 255;
            }
        }
        for (int cl = 0; cl < nclusters; cl++) {
            const uint8_t v = static_cast<uint8_t>(64 + (cl * 2654435761u >> 24) % 192);
            for (uint32_t i = cstart[cl]; i < cstart[cl + 1]; i++)
                dbg_clusters.view().at(points[i] & 0xFFFF, points[i] >> 16) = v;
        }
        Plane8 sv = dbg_segments.view(), qv = dbg_quads.view();
        for (int y = 0; y < H; y++) {
            for (int x = 0; x < W; x++) {
                const uint8_t g = img.at(x, y);
                sv.at(x, y) = static_cast<uint8_t>(g / 4);
                qv.at(x, y) = static_cast<uint8_t>(g / 4);
            }
        }
        for (int i = 0; i < ns; i++) {
            detail::draw_line(sv, segs[i].p0, segs[i].p1, 200);
            detail::draw_line(sv, segs[i].p1, segs[i].p1, 255);
        }
        for (int i = 0; i < nq; i++)
            for (int k = 0; k < 4; k++)
                detail::draw_line(qv, quads[i].p[k], quads[i].p[(k + 1) & 3], 255);
    }

    // ----------------------------------------------------------------- frame

    void run(const GrayView& gray, const PlanesIn& pl) {
        const Clock::time_point t_all = Clock::now();
        const int w = pl.mag.width, h = pl.mag.height;
        if (pl.mag.empty() || pl.theta.empty())
            throw InvalidArgument("Detector: magnitude and theta planes are required");
        if (w < ZT_MIN_WIDTH || h < ZT_MIN_HEIGHT || w > ZT_MAX_WIDTH || h > ZT_MAX_HEIGHT)
            throw InvalidArgument("Detector: frame " + std::to_string(w) + "x" + std::to_string(h) +
                                  " outside 16..2048");
        if (pl.theta.width != w || pl.theta.height != h)
            throw InvalidArgument("Detector: theta plane size differs from magnitude plane");
        if (pl.mag.stride < static_cast<std::ptrdiff_t>(2 * w) ||
            pl.theta.stride < static_cast<std::ptrdiff_t>(2 * w))
            throw InvalidArgument("Detector: plane stride shorter than a line");
        if (!gray.empty()) {
            if (gray.width != w || gray.height != h || gray.stride < w)
                throw InvalidArgument("Detector: gray frame size differs from the planes");
            img = gray;
        } else {
            if (pl.blur.empty() || pl.blur.width != w || pl.blur.height != h || pl.blur.stride < w)
                throw InvalidArgument(
                    "Detector: no gray frame and no blurred plane to decode from");
            img = pl.blur;
        }
        in = pl;
        setup(w, h);
        stats_quads_dropped = 0;

        const uint32_t ne = build_edges();
        Clock::time_point t0 = Clock::now();
        union_find(ne);
        stats.stage_ms[kUnionFind] = ms_since(t0);

        t0 = Clock::now();
        gather_clusters();
        stats.stage_ms[kClusters] = ms_since(t0);

        t0 = Clock::now();
        const int ns = fit_segments();
        stats.stage_ms[kSegments] = ms_since(t0);

        t0 = Clock::now();
        chain(ns);
        stats.stage_ms[kChains] = ms_since(t0);

        t0 = Clock::now();
        const int nq = find_quads(ns);
        stats.stage_ms[kQuads] = ms_since(t0);

        t0 = Clock::now();
        decode_quads(nq);
        stats.stage_ms[kDecode] = ms_since(t0);

        t0 = Clock::now();
        reconcile(nq);
        stats.stage_ms[kReconcile] = ms_since(t0);

        if (p.debug)
            draw_debug(ne, ns, nq);

        stats.edges = static_cast<int>(ne);
        stats.clusters = nclusters;
        stats.segments = ns;
        stats.quads = nq;
        stats.decoded = static_cast<int>(dets.size());
        stats.children_dropped = stats_children_dropped;
        stats.quads_dropped = stats_quads_dropped;
        stats.total_ms = ms_since(t_all) + stats.stage_ms[kPlanes];
    }
};

Detector::Detector(const std::vector<std::string>& families, const DetectorParams& params)
    : impl_(std::make_unique<Impl>(families, params)) {}
Detector::~Detector() = default;
Detector::Detector(Detector&&) noexcept = default;
Detector& Detector::operator=(Detector&&) noexcept = default;

const std::vector<Detection>& Detector::detect(const GrayView& gray) {
    const Clock::time_point t0 = Clock::now();
    impl_->compute_planes(gray);
    impl_->stats.stage_ms[kPlanes] = ms_since(t0);
    impl_->run(gray, impl_->planes.in());
    return impl_->dets;
}

const std::vector<Detection>& Detector::detect(const GrayView& gray, const PlanesIn& planes) {
    impl_->stats.stage_ms[kPlanes] = 0;
    impl_->run(gray, planes);
    return impl_->dets;
}

const DetectorParams& Detector::params() const {
    return impl_->p;
}
const std::vector<TagFamily>& Detector::families() const {
    return impl_->fams;
}
const DetectorStats& Detector::stats() const {
    return impl_->stats;
}

GrayView Detector::debug_image(const std::string& stage) const {
    const Impl& d = *impl_;
    if (!d.p.debug || d.W == 0)
        return {};
    if (stage == "edges")
        return d.dbg_edges.view();
    if (stage == "clusters")
        return d.dbg_clusters.view();
    if (stage == "segments")
        return d.dbg_segments.view();
    if (stage == "quads")
        return d.dbg_quads.view();
    return {};
}

}  // namespace zt
