// The detector: the stages of pipeline.hpp strung together on one frame,
// timed, with the planes made by the CPU backend when none are given. See
// detector.hpp for the stages and docs/detector.md for the parameters and
// their fixed-point translation.
#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <string>

#include "detect/pipeline.hpp"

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

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

int band_count(int threads) {
    return threads == 1 ? 1 : threads * 8;
}

}  // namespace

struct Detector::Impl {
    DetectorParams p;
    std::vector<TagFamily> fams;
    bool need_pol[2] = {false, false};  // [light_inside]
    detail::WorkerPool pool;

    // planes made here (detect(gray))
    std::vector<CpuPlanes> cpu;  // one per worker
    int planes_w = 0, planes_h = 0;
    zt_blur_coefs coefs{};
    PlaneSet planes;

    // the pipeline
    detail::EdgeStage edges;
    detail::ClusterStage clusters;
    detail::SegmentStage segments;
    detail::ChainStage chains;
    detail::QuadStage quads;
    detail::DecodeStage decode;
    detail::ReconcileStage reconcile;

    int W = 0, H = 0;
    Image<uint8_t> small;  // the decimated frame
    DetectorStats stats;
    Image<uint8_t> dbg_edges, dbg_clusters, dbg_segments, dbg_quads;

    static const DetectorParams& checked(const DetectorParams& p);
    static std::vector<TagFamily> load(const std::vector<std::string>& names);
    static bool needs(const std::vector<TagFamily>& fams, bool reversed) {
        for (const TagFamily& f : fams)
            if (f.reversed_border == reversed)
                return true;
        return false;
    }

    Impl(const std::vector<std::string>& names, const DetectorParams& params)
        : p(checked(params)),
          fams(load(names)),
          need_pol{needs(fams, false), needs(fams, true)},
          pool(std::max(1, params.threads)),
          edges(p, band_count(pool.threads())),
          // union-find: two row stripes per thread, for the pool's balance
          clusters(p, band_count(pool.threads()), 2 * pool.threads()),
          segments(p),
          chains(p, need_pol),
          quads(p, need_pol),
          decode(p, fams, pool.threads()),
          reconcile(p, fams) {
        coefs = blur_coefs_for_sigma(p.sigma);
        cpu.resize(pool.threads());
    }

    void setup(int w, int h) {
        if (w == W && h == H)
            return;
        W = w;
        H = h;
        const size_t n = static_cast<size_t>(w) * h;
        edges.resize(n);
        clusters.resize(n);
        chains.resize(w, h);
        quads.resize(n);
        if (p.debug) {
            dbg_edges.resize(w, h);
            dbg_clusters.resize(w, h);
            dbg_segments.resize(w, h);
            dbg_quads.resize(w, h);
        }
    }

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
        struct Ctx {
            Impl* self;
            const GrayView* gray;
            int tasks;
        } t{this, &gray, pool.threads() * 4};
        pool.run(
            t.tasks,
            [](void* ctx, int task, int worker) {
                auto* pt = static_cast<Ctx*>(ctx);
                const int h = pt->gray->height;
                const int y0 = static_cast<int>(static_cast<long long>(h) * task / pt->tasks);
                const int y1 = static_cast<int>(static_cast<long long>(h) * (task + 1) / pt->tasks);
                pt->self->cpu[worker].compute_rows(*pt->gray, pt->self->coefs,
                                                   pt->self->planes.out(), y0, y1);
            },
            &t);
    }

    detail::FrameInput frame_input(const GrayView& gray, const PlanesIn& pl) const {
        const int w = pl.mag.width, h = pl.mag.height;
        if (pl.mag.empty() || pl.theta.empty())
            throw InvalidArgument("Detector: magnitude and theta planes are required");
        try {
            check_cpu_frame_size(w, h);
        } catch (const InvalidArgument& e) {
            throw InvalidArgument(std::string("Detector: ") + e.what());
        }
        if (pl.theta.width != w || pl.theta.height != h)
            throw InvalidArgument("Detector: theta plane size differs from magnitude plane");
        if (pl.mag.stride < static_cast<std::ptrdiff_t>(2 * w) ||
            pl.theta.stride < static_cast<std::ptrdiff_t>(2 * w))
            throw InvalidArgument("Detector: plane stride shorter than a line");
        detail::FrameInput f;
        f.W = w;
        f.H = h;
        f.planes = pl;
        if (!gray.empty()) {
            if (gray.width != w || gray.height != h || gray.stride < w)
                throw InvalidArgument("Detector: gray frame size differs from the planes");
            f.img = gray;
        } else {
            if (pl.blur.empty() || pl.blur.width != w || pl.blur.height != h || pl.blur.stride < w)
                throw InvalidArgument(
                    "Detector: no gray frame and no blurred plane to decode from");
            f.img = pl.blur;
        }
        return f;
    }

    // Box average of each d x d block of gray into `small`.
    GrayView decimated(const GrayView& gray, int d) {
        const int w = gray.width / d, h = gray.height / d;
        small.resize(w, h);
        const Plane8 out = small.view();
        const int n = d * d;
        for (int y = 0; y < h; y++) {
            uint8_t* o = out.row(y);
            for (int x = 0; x < w; x++) {
                int s = 0;
                for (int j = 0; j < d; j++) {
                    const uint8_t* r = gray.row(y * d + j) + x * d;
                    for (int i = 0; i < d; i++)
                        s += r[i];
                }
                o[x] = static_cast<uint8_t>((s + n / 2) / n);
            }
        }
        return small.view();
    }

    // gray: the frame the planes were made from; full: the frame to refine
    // and decode on, `scale` times larger (1: gray itself).
    const std::vector<Detection>& run(const GrayView& gray, const PlanesIn& pl,
                                      const GrayView& full, int scale) {
        const Clock::time_point t_all = Clock::now();
        const detail::FrameInput f = frame_input(gray, pl);
        setup(f.W, f.H);

        const detail::EdgeList el = edges.run(f, clusters.forest(), pool, &stats.stage_ms[kEdges]);

        Clock::time_point t0 = Clock::now();
        clusters.merge(f, el, pool);
        stats.stage_ms[kUnionFind] = ms_since(t0);

        t0 = Clock::now();
        const detail::ClusterSet cs = clusters.gather(f, el, pool);
        stats.stage_ms[kClusters] = ms_since(t0);

        t0 = Clock::now();
        const detail::SegmentSet ss = segments.run(f, cs, pool);
        stats.stage_ms[kSegments] = ms_since(t0);

        t0 = Clock::now();
        const detail::ChainSet ch = chains.run(f, ss);
        stats.stage_ms[kChains] = ms_since(t0);

        t0 = Clock::now();
        const detail::QuadSet qs = quads.run(ss, ch);
        stats.stage_ms[kQuads] = ms_since(t0);

        t0 = Clock::now();
        detail::FrameInput fd = f;
        if (scale > 1) {
            // a pixel (x, y) of the small frame covers [d x, d x + d) of the full one
            for (int i = 0; i < qs.count; i++) {
                for (Vec2& c : qs.quad[i].p) {
                    c.x *= scale;
                    c.y *= scale;
                }
            }
            fd.img = full;
            fd.W = full.width;
            fd.H = full.height;
        }
        const detail::DecodeSet ds = decode.run(fd, qs, pool, scale == 1);
        stats.stage_ms[kDecode] = ms_since(t0);

        t0 = Clock::now();
        const std::vector<Detection>& dets = reconcile.run(ds);
        stats.stage_ms[kReconcile] = ms_since(t0);

        if (p.debug)
            draw_debug(f, el, cs, ss, qs, scale);

        stats.edges = static_cast<int>(el.count);
        stats.clusters = cs.count;
        stats.segments = ss.count;
        stats.quads = qs.count;
        stats.decoded = static_cast<int>(dets.size());
        stats.children_dropped = ch.dropped;
        stats.quads_dropped = qs.dropped;
        stats.memory_bytes = planes.blur.bytes() + planes.mag.bytes() + planes.theta.bytes() +
                             edges.bytes() + clusters.bytes() + segments.bytes() + chains.bytes() +
                             quads.bytes() + decode.bytes() + reconcile.bytes() +
                             dbg_edges.bytes() + dbg_clusters.bytes() + dbg_segments.bytes() +
                             dbg_quads.bytes();
        stats.total_ms = ms_since(t_all) + stats.stage_ms[kPlanes];
        return dets;
    }

    void draw_debug(const detail::FrameInput& f, const detail::EdgeList& el,
                    const detail::ClusterSet& cs, const detail::SegmentSet& ss,
                    const detail::QuadSet& qs, int scale) {
        std::memset(dbg_edges.data(), 0, dbg_edges.bytes());
        std::memset(dbg_clusters.data(), 0, dbg_clusters.bytes());
        for (int y = 0; y < H; y++) {
            for (int x = 0; x < W; x++) {
                const uint32_t c = el.code[static_cast<size_t>(y) * W + x];
                if (c != detail::kNone)
                    dbg_edges.view().at(x, y) = (c & 0xFFu) == 0xFFu ? 96 : 255;
            }
        }
        for (int cl = 0; cl < cs.count; cl++) {
            const uint8_t v = static_cast<uint8_t>(64 + (cl * 2654435761u >> 24) % 192);
            for (uint32_t i = cs.start[cl]; i < cs.start[cl + 1]; i++)
                dbg_clusters.view().at(cs.points[i] & 0xFFFF, cs.points[i] >> 16) = v;
        }
        Plane8 sv = dbg_segments.view(), qv = dbg_quads.view();
        for (int y = 0; y < H; y++) {
            for (int x = 0; x < W; x++) {
                const uint8_t g = f.img.at(x, y);
                sv.at(x, y) = static_cast<uint8_t>(g / 4);
                qv.at(x, y) = static_cast<uint8_t>(g / 4);
            }
        }
        for (int i = 0; i < ss.count; i++) {
            detail::draw_line(sv, ss.seg[i].p0, ss.seg[i].p1, 200);
            detail::draw_line(sv, ss.seg[i].p1, ss.seg[i].p1, 255);
        }
        for (int i = 0; i < qs.count; i++) {
            for (int k = 0; k < 4; k++) {
                const Vec2& a = qs.quad[i].p[k];
                const Vec2& b = qs.quad[i].p[(k + 1) & 3];
                detail::draw_line(qv, {a.x / scale, a.y / scale}, {b.x / scale, b.y / scale}, 255);
            }
        }
    }
};

const DetectorParams& Detector::Impl::checked(const DetectorParams& p) {
    auto bad = [](const std::string& what) { throw InvalidArgument("DetectorParams: " + what); };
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
    if (!(p.min_segment_length >= 0) || !(p.chain_radius_frac >= 0) || !(p.chain_radius_px >= 0))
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
    if (p.decimate < 1 || p.decimate > 4)
        bad("decimate must be 1..4");
    return p;
}

std::vector<TagFamily> Detector::Impl::load(const std::vector<std::string>& names) {
    if (names.empty())
        throw InvalidArgument("Detector: no tag family given");
    std::vector<TagFamily> fams;
    for (const std::string& n : names) {
        bool dup = false;
        for (const TagFamily& f : fams)
            dup |= f.name == n;
        if (!dup)
            fams.push_back(load_family(n));
    }
    return fams;
}

Detector::Detector(const std::vector<std::string>& families, const DetectorParams& params)
    : impl_(std::make_unique<Impl>(families, params)) {}
Detector::~Detector() = default;
Detector::Detector(Detector&&) noexcept = default;
Detector& Detector::operator=(Detector&&) noexcept = default;

const std::vector<Detection>& Detector::detect(const GrayView& gray) {
    const Clock::time_point t0 = Clock::now();
    const int d = impl_->p.decimate;
    if (d > 1 && gray.width / d >= ZT_MIN_WIDTH && gray.height / d >= ZT_MIN_HEIGHT) {
        check_planes_args(gray, PlanesOut{});
        const GrayView small = impl_->decimated(gray, d);
        impl_->compute_planes(small);
        impl_->stats.stage_ms[kPlanes] = ms_since(t0);
        return impl_->run(small, impl_->planes.in(), gray, d);
    }
    impl_->compute_planes(gray);
    impl_->stats.stage_ms[kPlanes] = ms_since(t0);
    return impl_->run(gray, impl_->planes.in(), gray, 1);
}

const std::vector<Detection>& Detector::detect(const GrayView& gray, const PlanesIn& planes) {
    impl_->stats.stage_ms[kPlanes] = 0;
    return impl_->run(gray, planes, gray, 1);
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
