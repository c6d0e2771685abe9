// The optimized CPU backend. Same arithmetic as the reference, through the same
// header, arranged for the compiler's vectorizer:
//   1. vertical 7-tap pass over one line of pixels -> Q8.6 values (16-bit lanes),
//      with the line padded by three replicated columns on each side;
//   2. horizontal 7-tap pass over those -> one line of B (Q8.4), padded by
//      one replicated column on each side, kept in a ring of three lines;
//   3. per output line: central differences of the three B lines, then
//      magnitude and theta (one datapath for both) and the 8-bit blurred plane.
// The pixel header's functions are branch-free and 16 bits wide, so each loop
// becomes SIMD code with 16-bit lanes (SSE2, AVX2 or AVX-512 through
// target_clones on x86-64, NEON on ARM). tests/planes checks with -fopt-info-vec
// that they do, with check_lane_width.sh that the lanes stay 16 bits wide, and
// that the result equals the reference.
#include <algorithm>

#include <zynqtag/cpu_planes.hpp>

// Not under TSan: the clones are picked by ifunc resolvers, which the dynamic
// loader runs before TSan's runtime is up, and instrumented they crash the
// program at load (the TSan build takes the default, SSE2 code).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_THREAD__)
#define ZT_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define ZT_SIMD_CLONES
#endif

namespace zt {
namespace {

constexpr int kPadV = ZT_BLUR_RADIUS;  // columns of padding around a vertical-pass line
constexpr int kPadB = 1;               // columns of padding around a line of B

// 1. vs[x] = the 7 rows of column x blurred vertically, for x in [0, w).
ZT_SIMD_CLONES void vertical_pass(const uint8_t* const rows[ZT_BLUR_TAPS], int w,
                                  const zt_blur_coefs& k, int16_t* __restrict vs) {
    const uint8_t* __restrict r0 = rows[0];
    const uint8_t* __restrict r1 = rows[1];
    const uint8_t* __restrict r2 = rows[2];
    const uint8_t* __restrict r3 = rows[3];
    const uint8_t* __restrict r4 = rows[4];
    const uint8_t* __restrict r5 = rows[5];
    const uint8_t* __restrict r6 = rows[6];
    const zt_blur_coefs kk = k;
    for (int x = 0; x < w; ++x) {  // ZT_VECTORIZE
        const int16_t t[ZT_BLUR_TAPS] = {
            zt_blur_pixel(r0[x]), zt_blur_pixel(r1[x]), zt_blur_pixel(r2[x]), zt_blur_pixel(r3[x]),
            zt_blur_pixel(r4[x]), zt_blur_pixel(r5[x]), zt_blur_pixel(r6[x])};
        vs[x] = zt_blur_tap7(t, &kk);
    }
}

// 2. b[x] = B at column x, from the padded vertical line (vs[-3 .. w+2] valid).
ZT_SIMD_CLONES void horizontal_pass(const int16_t* __restrict vs, int w, const zt_blur_coefs& k,
                                    uint16_t* __restrict b) {
    const zt_blur_coefs kk = k;
    for (int x = 0; x < w; ++x)  // ZT_VECTORIZE
        b[x] = zt_blur_finish(zt_blur_tap7(vs + x - kPadV, &kk));
}

// 3. The planes of one line from the B lines above, at and below it (each
// valid on [-1, w]), through zt_polar's three stages, each a loop over the line:
// one pixel's stages depend on each other, so the core overlaps many pixels of
// a short loop better than a few pixels of one long one (1.6x on AVX-512).
ZT_SIMD_CLONES void polar_fold_line(const uint16_t* __restrict up, const uint16_t* __restrict mid,
                                    const uint16_t* __restrict down, int w,
                                    uint16_t* __restrict num, uint16_t* __restrict den,
                                    uint16_t* __restrict scale, uint16_t* __restrict base,
                                    uint16_t* __restrict flip) {
    for (int x = 0; x < w; ++x) {  // ZT_VECTORIZE
        const zt_polar_state f =
            zt_polar_fold(zt_gradient(mid[x + 1], mid[x - 1]), zt_gradient(down[x], up[x]));
        num[x] = f.num;
        den[x] = f.den;
        scale[x] = f.scale;
        base[x] = f.base;
        flip[x] = f.flip;
    }
}

ZT_SIMD_CLONES void polar_ratio_line(const uint16_t* __restrict num, const uint16_t* __restrict den,
                                     int w, uint16_t* __restrict t) {
    for (int x = 0; x < w; ++x)  // ZT_VECTORIZE
        t[x] = zt_polar_ratio(num[x], den[x]);
}

ZT_SIMD_CLONES void polar_finish_line(const uint16_t* __restrict t,
                                      const uint16_t* __restrict scale,
                                      const uint16_t* __restrict base,
                                      const uint16_t* __restrict flip, int w,
                                      uint16_t* __restrict mag, uint16_t* __restrict theta) {
    for (int x = 0; x < w; ++x) {  // ZT_VECTORIZE
        const zt_polar_state f = {0, 0, scale[x], base[x], flip[x]};
        zt_polar_finish(t[x], &f, &mag[x], &theta[x]);
    }
}

ZT_SIMD_CLONES void blur_line(const uint16_t* __restrict mid, int w, uint8_t* __restrict blur) {
    for (int x = 0; x < w; ++x)  // ZT_VECTORIZE
        blur[x] = zt_blur_to_u8(mid[x]);
}

}  // namespace

void CpuPlanes::PolarLines::resize(std::size_t w) {
    for (auto* line : {&num, &den, &scale, &base, &flip, &t, &unused})
        if (line->size() < w)
            line->resize(w);
}

void CpuPlanes::compute(const GrayView& in, const zt_blur_coefs& k, const PlanesOut& out) {
    check_planes_args(in, out);
    check_blur_coefs(k);
    compute_rows(in, k, out, 0, in.height);
}

void CpuPlanes::compute_rows(const GrayView& in, const zt_blur_coefs& k, const PlanesOut& out,
                             int y0, int y1) {
    const int w = in.width, h = in.height;
    const std::size_t vs_len = static_cast<std::size_t>(w + 2 * kPadV);
    const std::size_t b_len = static_cast<std::size_t>(w + 2 * kPadB);
    if (vsum_.size() < vs_len)
        vsum_.resize(vs_len);
    if (blur_.size() < 3 * b_len)
        blur_.resize(3 * b_len);
    polar_.resize(static_cast<std::size_t>(w));
    int16_t* vs = vsum_.data() + kPadV;
    uint16_t* ring = blur_.data();
    int ring_row[3] = {-1, -1, -1};  // which clamped B line each slot holds

    // Pointer to line r of B (r clamped into the frame), computing it if needed.
    auto b_line = [&](int r) -> const uint16_t* {
        r = zt_clamp_coord(r, h);
        const int slot = r % 3;
        uint16_t* line = ring + static_cast<std::size_t>(slot) * b_len + kPadB;
        if (ring_row[slot] == r)
            return line;
        const uint8_t* rows[ZT_BLUR_TAPS];
        for (int j = 0; j < ZT_BLUR_TAPS; ++j)
            rows[j] = in.row(zt_clamp_coord(r + j - ZT_BLUR_RADIUS, h));
        vertical_pass(rows, w, k, vs);
        for (int p = 1; p <= kPadV; ++p) {
            vs[-p] = vs[0];
            vs[w - 1 + p] = vs[w - 1];
        }
        horizontal_pass(vs, w, k, line);
        line[-1] = line[0];
        line[w] = line[w - 1];
        ring_row[slot] = r;
        return line;
    };

    for (int y = y0; y < y1; ++y) {
        // Slots are r % 3, so the three distinct clamped lines never collide.
        const uint16_t* up = b_line(y - 1);
        const uint16_t* mid = b_line(y);
        const uint16_t* down = b_line(y + 1);
        // one datapath gives both planes; a plane not asked for goes to scratch
        if (!out.mag.empty() || !out.theta.empty()) {
            PolarLines& p = polar_;
            polar_fold_line(up, mid, down, w, p.num.data(), p.den.data(), p.scale.data(),
                            p.base.data(), p.flip.data());
            polar_ratio_line(p.num.data(), p.den.data(), w, p.t.data());
            polar_finish_line(p.t.data(), p.scale.data(), p.base.data(), p.flip.data(), w,
                              out.mag.empty() ? p.unused.data() : out.mag.row(y),
                              out.theta.empty() ? p.unused.data() : out.theta.row(y));
        }
        if (!out.blur.empty())
            blur_line(mid, w, out.blur.row(y));
    }
}

}  // namespace zt
