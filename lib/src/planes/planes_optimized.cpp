// The optimized CPU backend. Same arithmetic as the reference, through the same
// header, arranged for the compiler's vectorizer:
//   1. vertical 7-tap pass over one line of pixels -> Q8.10 sums (u32 lanes),
//      with the line padded by three replicated columns on each side;
//   2. horizontal 7-tap pass over those sums -> one line of B (Q8.4), padded by
//      one replicated column on each side, kept in a ring of three lines;
//   3. per output line: central differences of the three B lines, then
//      magnitude and theta (one CORDIC for both) and the 8-bit blurred plane.
// The pixel header's functions are branch-free, so each loop becomes SIMD code
// (SSE2, AVX2 or AVX-512 through target_clones on x86-64, NEON on ARM). tests/planes checks
// with -fopt-info-vec that they do, and that the result equals the reference.
#include <algorithm>

#include <zynqtag/cpu_planes.hpp>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define ZT_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define ZT_SIMD_CLONES
#endif

namespace zt {
namespace {

constexpr int kPadV = ZT_BLUR_RADIUS;  // columns of padding around a line of sums
constexpr int kPadB = 1;               // columns of padding around a line of B

// 1. vs[x] = sum over the 7 rows of c * pixel, for x in [0, w).
ZT_SIMD_CLONES void vertical_pass(const uint8_t* const rows[ZT_BLUR_TAPS], int w,
                                  const zt_blur_coefs& k, uint32_t* __restrict vs) {
    const uint8_t* __restrict r0 = rows[0];
    const uint8_t* __restrict r1 = rows[1];
    const uint8_t* __restrict r2 = rows[2];
    const uint8_t* __restrict r3 = rows[3];
    const uint8_t* __restrict r4 = rows[4];
    const uint8_t* __restrict r5 = rows[5];
    const uint8_t* __restrict r6 = rows[6];
    const zt_blur_coefs kk = k;
    for (int x = 0; x < w; ++x) {  // ZT_VECTORIZE
        const uint32_t t[ZT_BLUR_TAPS] = {r0[x], r1[x], r2[x], r3[x], r4[x], r5[x], r6[x]};
        vs[x] = zt_blur_tap7(t, &kk);
    }
}

// 2. b[x] = B at column x, from the padded sums (vs[-3 .. w+2] valid).
ZT_SIMD_CLONES void horizontal_pass(const uint32_t* __restrict vs, int w, const zt_blur_coefs& k,
                                    uint16_t* __restrict b) {
    const zt_blur_coefs kk = k;
    for (int x = 0; x < w; ++x)  // ZT_VECTORIZE
        b[x] = static_cast<uint16_t>(zt_blur_finish(zt_blur_tap7(vs + x - kPadV, &kk)));
}

// 3. The planes of one line from the B lines above, at and below it
// (each valid on [-1, w]).
ZT_SIMD_CLONES void magnitude_line(const uint16_t* __restrict up, const uint16_t* __restrict mid,
                                   const uint16_t* __restrict down, int w,
                                   uint16_t* __restrict mag) {
    for (int x = 0; x < w; ++x)  // ZT_VECTORIZE
        mag[x] = zt_magnitude(zt_gradient(mid[x + 1], mid[x - 1]), zt_gradient(down[x], up[x]));
}

ZT_SIMD_CLONES void theta_line(const uint16_t* __restrict up, const uint16_t* __restrict mid,
                               const uint16_t* __restrict down, int w, uint16_t* __restrict theta) {
    for (int x = 0; x < w; ++x)  // ZT_VECTORIZE
        theta[x] = zt_theta(zt_gradient(mid[x + 1], mid[x - 1]), zt_gradient(down[x], up[x]));
}

ZT_SIMD_CLONES void polar_line(const uint16_t* __restrict up, const uint16_t* __restrict mid,
                               const uint16_t* __restrict down, int w, uint16_t* __restrict mag,
                               uint16_t* __restrict theta) {
    for (int x = 0; x < w; ++x)  // ZT_VECTORIZE
        zt_polar(zt_gradient(mid[x + 1], mid[x - 1]), zt_gradient(down[x], up[x]), &mag[x],
                 &theta[x]);
}

ZT_SIMD_CLONES void blur_line(const uint16_t* __restrict mid, int w, uint8_t* __restrict blur) {
    for (int x = 0; x < w; ++x)  // ZT_VECTORIZE
        blur[x] = zt_blur_to_u8(mid[x]);
}

}  // namespace

void CpuPlanes::compute(const GrayView& in, const zt_blur_coefs& k, const PlanesOut& out) {
    check_planes_args(in, out);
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
    uint32_t* vs = vsum_.data() + kPadV;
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
        // one CORDIC gives both planes; alone, each costs the same
        if (!out.mag.empty() && !out.theta.empty())
            polar_line(up, mid, down, w, out.mag.row(y), out.theta.row(y));
        else if (!out.mag.empty())
            magnitude_line(up, mid, down, w, out.mag.row(y));
        else if (!out.theta.empty())
            theta_line(up, mid, down, w, out.theta.row(y));
        if (!out.blur.empty())
            blur_line(mid, w, out.blur.row(y));
    }
}

}  // namespace zt
