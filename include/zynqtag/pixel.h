/* SPDX-License-Identifier: (GPL-2.0 OR MIT) */
/*
 * zynqtag pixel pipeline: the one definition of the per-pixel arithmetic.
 *
 * Included by the HLS core (hls/), the kernel driver's hardware model
 * (kernel/) and the library's CPU backends (lib/), so all three agree to
 * the bit. The specification it implements is docs/pixel-pipeline.md.
 *
 * Rules for this file: C99, integers only, no libc, no division in the
 * per-pixel functions (the coefficient set-up, run once per sigma, divides
 * by 32-bit values only, which every target can do). Right shifts of
 * negative values are arithmetic on every compiler zynqtag supports (GCC,
 * Clang, Vitis HLS); the per-pixel code below relies on that.
 *
 * Fixed-point formats (Qm.n = m integer bits, n fraction bits):
 *   input pixel       Q8.0   0..255
 *   blur coefficient  Q0.10  c[0..3], c[0] + 2*(c[1] + c[2] + c[3]) == 1024
 *   vertical sum      Q8.10  0..261120           (18 bits)
 *   2-D sum           Q8.20  0..267386880        (28 bits)
 *   blurred B         Q8.4   0..4080             (12 bits, rounded)
 *   gradient gx, gy   Q9.4   -4080..4080         (13 bits signed)
 *   magnitude         Q9.4   0..5770  sqrt(gx^2 + gy^2) within 1 LSB (CORDIC)
 *   theta             binary angle, 65536 == 2 pi, atan2(gy, gx), y down
 */
#ifndef ZYNQTAG_PIXEL_H
#define ZYNQTAG_PIXEL_H

#ifdef __KERNEL__
#include <linux/types.h>
#else
#include <stdint.h> /* freestanding header, not libc */
#endif

/* Frame limits: the HLS line buffers are sized for ZT_MAX_WIDTH. */
#define ZT_MIN_WIDTH 16
#define ZT_MAX_WIDTH 2048
#define ZT_MIN_HEIGHT 16
#define ZT_MAX_HEIGHT 2048

/* Blur: 7 taps, symmetric, separable; the window is fixed in hardware. */
#define ZT_BLUR_RADIUS 3
#define ZT_BLUR_TAPS (2 * ZT_BLUR_RADIUS + 1)
#define ZT_COEF_BITS 10
#define ZT_COEF_ONE (1u << ZT_COEF_BITS)
#define ZT_BLUR_FRAC_BITS 4
/* sigma in hundredths of a pixel; 0 means no blur */
#define ZT_SIGMA_MAX_CENTI 200
#define ZT_SIGMA_DEFAULT_CENTI 80

/* Largest values of each plane, for consumers that scale them. */
#define ZT_BLUR_MAX (255u << ZT_BLUR_FRAC_BITS)
#define ZT_GRAD_MAX ((int32_t)ZT_BLUR_MAX)
#define ZT_MAG_MAX 5770u
#define ZT_THETA_ONE_TURN 65536u

/* CORDIC iterations: the residual angle is < atan(2^-11) = 0.028 deg, well
 * inside the 0.1 degree budget, and each iteration is a pipeline stage in the
 * FPGA and ~6 vector operations on a CPU.
 */
#define ZT_CORDIC_ITERATIONS 12
/* Gradients are scaled up before CORDIC so shifts lose no precision.
 * 4080 * sqrt(2) * 1.647 (CORDIC gain) << 16 < 2^31: int32 never overflows.
 */
#define ZT_CORDIC_PRESHIFT 16

/* Fixed-trip loops of the per-pixel functions are unrolled completely: in the
 * FPGA they become pipeline stages, on CPUs the vectorizer needs straight
 * code. HLS pragmas go first in the loop body, the GCC one before the loop.
 */
#if defined(__SYNTHESIS__)
#define ZT_UNROLL_LOOP
#define ZT_UNROLL_BODY _Pragma("HLS UNROLL")
#elif defined(__GNUC__)
#define ZT_UNROLL_LOOP _Pragma("GCC unroll 32")
#define ZT_UNROLL_BODY
#else
#define ZT_UNROLL_LOOP
#define ZT_UNROLL_BODY
#endif

struct zt_blur_coefs {
	uint16_t c[ZT_BLUR_RADIUS + 1]; /* Q0.10, c[0] is the centre tap */
};

/* ------------------------------------------------------------------ */
/* Coefficient set-up (once per sigma, not per pixel)                  */
/* ------------------------------------------------------------------ */

/* exp(-x) for x in Q16.16, x <= 16, result in Q2.30. Computed as
 * exp(-x/256)^256: a three-term series for the small argument, then eight
 * squarings. Integer-only so the kernel can run it.
 */
static inline uint32_t zt_exp_neg_q16(uint32_t x_q16)
{
	uint64_t u = (uint64_t)x_q16 << 6; /* x / 256 in Q30 */
	uint64_t u2 = (u * u) >> 30;
	uint64_t u3 = (u2 * u) >> 30;
	/* 1 - u + u^2/2 - u^3/6; 178956971 = round(2^30 / 6) */
	uint64_t e = (1ull << 30) - u + (u2 >> 1) - ((u3 * 178956971ull) >> 30);
	int i;

	for (i = 0; i < 8; i++)
		e = (e * e) >> 30;
	return (uint32_t)e;
}

/*
 * Coefficients of the 7-tap Gaussian for sigma (hundredths of a pixel,
 * clamped to 0..ZT_SIGMA_MAX_CENTI), normalised to sum exactly to 1024. The
 * kernel is truncated at radius 3: exact to 3 sigma up to sigma 1.0.
 */
static inline void zt_blur_coefs_from_sigma(uint32_t sigma_centi,
					    struct zt_blur_coefs *k)
{
	uint32_t w[ZT_BLUR_RADIUS + 1];
	uint32_t sum, side;
	uint32_t i;

	if (sigma_centi > ZT_SIGMA_MAX_CENTI)
		sigma_centi = ZT_SIGMA_MAX_CENTI;
	if (sigma_centi == 0) {
		k->c[0] = ZT_COEF_ONE;
		for (i = 1; i <= ZT_BLUR_RADIUS; i++)
			k->c[i] = 0;
		return;
	}
	/* w[i] = exp(-i^2 / (2 sigma^2)) in Q16; i^2/(2 s^2) = i^2*5000/sc^2 */
	for (i = 0; i <= ZT_BLUR_RADIUS; i++) {
		uint32_t x = ((i * i * 5000u) << 16) / (sigma_centi * sigma_centi);

		w[i] = x >= (16u << 16) ? 0 : zt_exp_neg_q16(x) >> 14;
	}
	sum = w[0] + 2 * (w[1] + w[2] + w[3]);
	side = 0;
	for (i = 1; i <= ZT_BLUR_RADIUS; i++) {
		k->c[i] = (uint16_t)((w[i] * ZT_COEF_ONE + sum / 2) / sum);
		side += k->c[i];
	}
	/* the centre tap absorbs the rounding, so the gain is exactly 1 */
	k->c[0] = (uint16_t)(ZT_COEF_ONE - 2 * side);
}

/* ------------------------------------------------------------------ */
/* Per-pixel arithmetic                                                */
/* ------------------------------------------------------------------ */

/* One 7-tap symmetric pass. t[3] is the centre sample. Used vertically on
 * 8-bit pixels (result Q8.10) and then horizontally on those sums (Q8.20).
 * No rounding between the passes, so the order of the passes is free.
 */
static inline uint32_t zt_blur_tap7(const uint32_t t[ZT_BLUR_TAPS],
				    const struct zt_blur_coefs *k)
{
	return k->c[0] * t[3] + k->c[1] * (t[2] + t[4]) +
	       k->c[2] * (t[1] + t[5]) + k->c[3] * (t[0] + t[6]);
}

/* Q8.20 2-D sum to the Q8.4 blurred value B, rounded half up. */
static inline uint32_t zt_blur_finish(uint32_t sum_q20)
{
	return (sum_q20 + (1u << 15)) >> 16;
}

/* Q8.4 blurred value to the 8-bit blurred plane, rounded half up. */
static inline uint8_t zt_blur_to_u8(uint32_t b_q4)
{
	return (uint8_t)((b_q4 + (1u << (ZT_BLUR_FRAC_BITS - 1))) >>
			 ZT_BLUR_FRAC_BITS);
}

/* Central difference of the blurred image; callers pass the clamped
 * (replicated-border) neighbours, B(x+1) - B(x-1).
 */
static inline int32_t zt_gradient(uint32_t b_next, uint32_t b_prev)
{
	return (int32_t)b_next - (int32_t)b_prev;
}

/* atan(2^-i) as a 32-bit binary angle (2^32 == 2 pi), rounded. */
#define ZT_CORDIC_ATAN_TABLE                                                  \
	{                                                                     \
		0x20000000u, 0x12e4051eu, 0x09fb385bu, 0x051111d4u,           \
		0x028b0d43u, 0x0145d7e1u, 0x00a2f61eu, 0x00517c55u,           \
		0x0028be53u, 0x00145f2fu, 0x000a2f98u, 0x000517ccu,           \
	}

/* 1 / prod(sqrt(1 + 2^-2i)), i < 12, the inverse CORDIC gain, in Q0.16. */
#define ZT_CORDIC_INV_GAIN_Q16 39797u
/* The CORDIC x is |g| * gain << ZT_CORDIC_PRESHIFT; it is taken >> 14 (16 bits)
 * before the gain multiply so the product fits 32 bits.
 */
#define ZT_CORDIC_MAG_SHIFT 14

/*
 * Polar form of the gradient, by CORDIC in vectoring mode: shifts and adds
 * only, one shared datapath for both planes.
 *   theta: atan2(gy, gx) as a 16-bit binary angle (65536 == 2 pi); (0,0) -> 0.
 *   mag:   |g| in Q9.4, within 1 LSB of sqrt(gx^2 + gy^2), at most ZT_MAG_MAX.
 * The left half-plane is folded onto the right by a half turn first, so the
 * iterations start within their +-99.7 degree convergence range. Written
 * branch-free (selects, not jumps) so compilers vectorize it.
 */
static inline void zt_polar(int32_t gx, int32_t gy, uint16_t *mag,
			    uint16_t *theta)
{
	static const uint32_t atan_table[ZT_CORDIC_ITERATIONS] =
		ZT_CORDIC_ATAN_TABLE;
	const int32_t left = gx < 0;
	int32_t x = (left ? -gx : gx) * (1 << ZT_CORDIC_PRESHIFT);
	int32_t y = (left ? -gy : gy) * (1 << ZT_CORDIC_PRESHIFT);
	uint32_t angle = left ? 0x80000000u : 0u;
	uint32_t m;
	int i;

	ZT_UNROLL_LOOP
	for (i = 0; i < ZT_CORDIC_ITERATIONS; i++) {
		ZT_UNROLL_BODY
		const int32_t xs = x >> i, ys = y >> i;
		const int32_t down = y > 0;

		x += down ? ys : -ys;
		y -= down ? xs : -xs;
		angle += down ? atan_table[i] : 0u - atan_table[i];
	}
	m = ((uint32_t)x >> ZT_CORDIC_MAG_SHIFT) * ZT_CORDIC_INV_GAIN_Q16;
	*mag = (uint16_t)((m + (1u << (2 * ZT_CORDIC_PRESHIFT - ZT_CORDIC_MAG_SHIFT - 1))) >>
			  (2 * ZT_CORDIC_PRESHIFT - ZT_CORDIC_MAG_SHIFT));
	*theta = (gx | gy) ? (uint16_t)((angle + 0x8000u) >> 16) : 0;
}

/* The magnitude plane alone (same datapath as zt_polar). */
static inline uint16_t zt_magnitude(int32_t gx, int32_t gy)
{
	uint16_t mag, theta;

	zt_polar(gx, gy, &mag, &theta);
	return mag;
}

/* The theta plane alone (same datapath as zt_polar). */
static inline uint16_t zt_theta(int32_t gx, int32_t gy)
{
	uint16_t mag, theta;

	zt_polar(gx, gy, &mag, &theta);
	return theta;
}

/* Border rule for every stage: coordinates outside the frame are clamped
 * to the nearest edge (replicate).
 */
static inline int32_t zt_clamp_coord(int32_t v, int32_t size)
{
	return v < 0 ? 0 : (v >= size ? size - 1 : v);
}

#endif /* ZYNQTAG_PIXEL_H */
