// Edges (the original's step 3, calcEdges) and their counting sort (step 4's
// order): each strong pixel and its right, down, down-right and down-left
// neighbours form an edge when both are strong and their gradient directions
// differ by at most max_edge_cost; the weight is that difference scaled to
// 0..edge_weight_scale. The frame is cut into row bands: pass 1 finds each
// band's edges and their weight histogram, the histograms become offsets,
// pass 2 scatters each band's edges in scan order, so the sorted list is the
// same for any number of bands or threads.
#include <algorithm>
#include <chrono>
#include <cstdlib>

#include "detect/pipeline.hpp"

namespace zt {
namespace detail {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
}  // namespace

EdgeStage::EdgeStage(const DetectorParams& p, int bands)
    : min_mag_(p.min_mag),
      max_edge_cost_(p.max_edge_cost),
      scale_(p.edge_weight_scale),
      bands_(bands),
      hist_(static_cast<size_t>(bands) * (p.edge_weight_scale + 1)),
      strong_(static_cast<size_t>(bands)),
      band_y_(static_cast<size_t>(bands) + 1) {
    // n = d * scale < 2^kBits (d <= max_edge_cost <= 32768, scale <= 254).
    // With l = ceil(log2 m) and shift = kBits + l, M = ceil(2^shift / m)
    // gives floor(n / m) = (n * M) >> shift for every n < 2^kBits: M * m -
    // 2^shift < m <= 2^l, so the error stays below 2^shift / n (Granlund and
    // Montgomery, 1994); checked against the division for every m and d.
    constexpr int kBits = 23;
    const uint64_t m = static_cast<uint64_t>(std::max(1, max_edge_cost_));
    int l = 0;
    while ((uint64_t{1} << l) < m)
        l++;
    recip_shift_ = kBits + l;
    recip_ = ((uint64_t{1} << recip_shift_) + m - 1) / m;
}

void EdgeStage::resize(size_t pixels) {
    code_.resize(pixels);
}

// Rows of band b: [band_y0(b), band_y0(b + 1)).
int EdgeStage::band_y0(int H, int b) const {
    return static_cast<int>(static_cast<long long>(H) * b / bands_);
}

// Pass 1 over one band: each strong pixel's node, its four edge costs and the
// band's cost histogram.
void EdgeStage::edges_band(const FrameInput& f, UfForest forest, int b) {
    const int S = scale_;
    const int W = f.W, H = f.H;
    const PlanesIn& in = f.planes;
    uint32_t* hb = &hist_[static_cast<size_t>(b) * (S + 1)];
    std::fill(hb, hb + S + 1, 0u);
    const int min_mag = min_mag_;
    const int maxc = max_edge_cost_;
    const uint64_t recip = recip_;
    const int rshift = recip_shift_;
    const int dx[4] = {1, 0, 1, -1};
    const int dy[4] = {0, 1, 1, 1};
    uint32_t strong = 0;
    for (int y = band_y0(H, b); y < band_y0(H, b + 1); y++) {
        const uint16_t* m = in.mag.row(y);
        const uint16_t* t = in.theta.row(y);
        uint32_t* c = &code_[static_cast<size_t>(y) * W];
        uint32_t* par = &forest.parent[static_cast<size_t>(y) * W];
        UfStats* st = &forest.stats[static_cast<size_t>(y) * W];
        for (int x = 0; x < W; x++) {
            if (m[x] < min_mag) {
                c[x] = kNone;
                continue;
            }
            const uint32_t idx = static_cast<uint32_t>(y) * W + x;
            par[x] = idx;
            st[x] = UfStats{1, t[x], t[x], m[x], m[x]};
            strong++;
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
                // original: (int)(thetaErr / maxEdgeCost * WEIGHT_SCALE), i.e.
                // d * S / maxc, by the exact reciprocal (see the constructor)
                const uint32_t cost = static_cast<uint32_t>(
                    (static_cast<uint64_t>(static_cast<uint32_t>(d * S)) * recip) >> rshift);
                packed &= ~(0xFFu << (8 * k));
                packed |= cost << (8 * k);
                hb[cost]++;
            }
            c[x] = packed;
        }
    }
    strong_[b] = strong;
}

// Pass 2 over one band: the band's edges into their buckets at the offsets
// the histograms give, in scan order.
void EdgeStage::scatter_band(const FrameInput& f, int b) {
    const int S = scale_;
    const int W = f.W;
    uint32_t* pos = &hist_[static_cast<size_t>(b) * (S + 1)];  // now offsets
    // local pointers: through the members, every store made the compiler
    // reload edges_'s pointer (a third of the loop's instructions on armhf)
    uint32_t* const out = edges_.data();
    const uint32_t* const code = code_.data();
    for (int y = band_y0(f.H, b); y < band_y0(f.H, b + 1); y++) {
        const uint32_t* c = &code[static_cast<size_t>(y) * W];
        for (int x = 0; x < W; x++) {
            const uint32_t packed = c[x];
            // most pixels have no edge: without the hint GCC computes the four
            // buckets before this test, for every pixel (armhf: twice the work)
            if (__builtin_expect(packed == kNone, 1))
                continue;
            const uint32_t idx = static_cast<uint32_t>(y) * W + x;
            for (int k = 0; k < 4; k++) {
                const uint32_t cost = (packed >> (8 * k)) & 0xFFu;
                if (cost == 0xFFu)
                    continue;
                out[pos[cost]++] = idx * 4 + k;
            }
        }
    }
}

EdgeList EdgeStage::run(const FrameInput& f, UfForest forest, WorkerPool& pool,
                        double stage_ms[2]) {
    struct Ctx {
        EdgeStage* self;
        const FrameInput* f;
        UfForest forest;
        bool scatter;
    } ctx{this, &f, forest, false};
    auto fn = [](void* c, int task, int) {
        auto* x = static_cast<Ctx*>(c);
        if (x->scatter)
            x->self->scatter_band(*x->f, task);
        else
            x->self->edges_band(*x->f, x->forest, task);
    };
    Clock::time_point t0 = Clock::now();
    for (int b = 0; b <= bands_; b++)
        band_y_[b] = band_y0(f.H, b);
    pool.run(bands_, fn, &ctx);
    stage_ms[0] = ms_since(t0);
    t0 = Clock::now();
    // histograms to per-band offsets: bucket by bucket, band by band
    const int S = scale_;
    uint32_t total = 0;
    for (int c = 0; c <= S; c++) {
        for (int b = 0; b < bands_; b++) {
            uint32_t& h = hist_[static_cast<size_t>(b) * (S + 1) + c];
            const uint32_t n = h;
            h = total;
            total += n;
        }
    }
    edges_.fit(total);
    ctx.scatter = true;
    pool.run(bands_, fn, &ctx);
    stage_ms[1] = ms_since(t0);
    EdgeList out;
    out.edge = edges_.data();
    out.count = total;
    out.code = code_.data();
    out.forest = forest;
    for (int b = 0; b < bands_; b++)
        out.strong += strong_[b];
    out.bands = bands_;
    out.buckets = S + 1;
    out.band_y = band_y_.data();
    out.band_strong = strong_.data();
    out.band_end = hist_.data();  // the scatter left each band's bucket ends
    return out;
}

}  // namespace detail
}  // namespace zt
