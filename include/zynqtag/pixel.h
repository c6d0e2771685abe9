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
 *   blur pass value   Q8.6   0..16320   after each 7-tap pass (int16)
 *   blurred B         Q8.4   0..4080    (12 bits, rounded)
 *   gradient gx, gy   Q9.4   -4080..4080 (int16)
 *   magnitude         Q9.4   0..5770, within 0.75 LSB of sqrt(gx^2 + gy^2)
 *   theta             binary angle, 65536 == 2 pi, atan2(gy, gx), y down,
 *                     within 0.01 degree of the exact angle
 *
 * Every intermediate value fits 16 bits and every product is the high half of
 * a 16 x 16 bit multiply: on CPUs that is one SIMD lane of 16 bits (32 pixels
 * per AVX-512 instruction, 8 per NEON one), in the FPGA one DSP slice.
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
#define ZT_PASS_FRAC_BITS 6 /* Q8.6 between and after the two passes */
/* sigma in hundredths of a pixel; 0 means no blur */
#define ZT_SIGMA_MAX_CENTI 200
#define ZT_SIGMA_DEFAULT_CENTI 80

/* Largest values of each plane, for consumers that scale them. */
#define ZT_BLUR_MAX (255u << ZT_BLUR_FRAC_BITS)
#define ZT_GRAD_MAX ((int16_t)ZT_BLUR_MAX)
#define ZT_MAG_MAX 5770u
#define ZT_THETA_ONE_TURN 65536u

/* c[0] is the centre tap; the passes use only c[1..3] (c[0] is implied by
 * the unit gain). See zt_blur_coefs_valid for the sets they accept.
 */
struct zt_blur_coefs {
	uint16_t c[ZT_BLUR_RADIUS + 1]; /* Q0.10 */
};

/* The smallest centre tap of a valid set. It keeps each side tap below 512
 * (so c_i << 6 fits int16 in zt_blur_tap7) and the vertical pass non-negative
 * (docs/pixel-pipeline.md); zt_blur_coefs_from_sigma never gives less than 222.
 */
#define ZT_COEF_CENTRE_MIN 64

/* Nonzero for a set the datapath is defined for: unit gain and a centre tap
 * of at least ZT_COEF_CENTRE_MIN. The FPGA core, like its model, refuses a
 * frame with any other set.
 */
static inline int zt_blur_coefs_valid(const struct zt_blur_coefs *k)
{
	return k->c[0] >= ZT_COEF_CENTRE_MIN &&
	       k->c[0] + 2u * ((uint32_t)k->c[1] + k->c[2] + k->c[3]) == ZT_COEF_ONE;
}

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
/* 16-bit fixed-point primitives                                       */
/* ------------------------------------------------------------------ */

/* High half of a 16 x 16 bit product, unsigned and signed: one DSP48 slice in
 * the FPGA, one pmulhuw / pmulhw on x86 (vmull + vmovn on NEON). How they are
 * written matters to GCC 12's vectorizer, which must see 16-bit operand types:
 * the unsigned one's result often feeds another product, and with a 32-bit
 * product GCC drops that result's 16-bit type and widens the next multiply
 * to 32-bit lanes; a 64-bit product keeps it. The signed one (the blur's; no
 * product feeds another) is written in 32 bits, since its 64-bit form widens
 * the short remainder loops. tests/planes/check_lane_width.sh guards both.
 * Vitis HLS and compilers for 32-bit targets size the multiply by its operands.
 */
static inline uint16_t zt_mulhi_u16(uint16_t a, uint16_t b)
{
	return (uint16_t)(((uint64_t)a * b) >> 16);
}

static inline int16_t zt_mulhi_s16(int16_t a, int16_t b)
{
	return (int16_t)(((int32_t)a * b) >> 16);
}

/* ------------------------------------------------------------------ */
/* Stage 1: Gaussian blur                                              */
/* ------------------------------------------------------------------ */

/* An input pixel as a pass value, Q8.6. */
static inline int16_t zt_blur_pixel(uint8_t p)
{
	return (int16_t)(p << ZT_PASS_FRAC_BITS);
}

/*
 * One 7-tap symmetric pass on Q8.6 values; t[3] is the centre. Used vertically
 * on zt_blur_pixel() values and then horizontally on the results. Written as
 * the centre plus each weighted pair's difference from it,
 *     t3 + sum_i floor(c_i * (t[3-i] + t[3+i] - 2 t3) / 1024),
 * which equals the weighted sum before the floors (c0 = 1024 - 2 sum c_i) but
 * keeps every term in 16 bits: the differences are within +-32640, c_i << 6 <
 * 2^15, and a flat input (all differences 0) passes through exactly. Each
 * floor loses less than one unit, so on inputs in 0..16320 the result is in
 * -2..16320, and in 0..16320 on pixels (docs/pixel-pipeline.md has the bound).
 */
static inline int16_t zt_blur_tap7(const int16_t t[ZT_BLUR_TAPS],
				   const struct zt_blur_coefs *k)
{
	const int16_t twice = (int16_t)(2 * t[3]);

	return (int16_t)(t[3] +
		zt_mulhi_s16((int16_t)(t[2] + t[4] - twice), (int16_t)(k->c[1] << 6)) +
		zt_mulhi_s16((int16_t)(t[1] + t[5] - twice), (int16_t)(k->c[2] << 6)) +
		zt_mulhi_s16((int16_t)(t[0] + t[6] - twice), (int16_t)(k->c[3] << 6)));
}

/* Q8.6 result of the second pass to the Q8.4 blurred value B, rounded half up.
 * The second pass can end at most 2 units below 0, so B >= 0.
 */
static inline uint16_t zt_blur_finish(int16_t h)
{
	return (uint16_t)((int16_t)(h + 2) >> 2);
}

/* Q8.4 blurred value to the 8-bit blurred plane, rounded half up. */
static inline uint8_t zt_blur_to_u8(uint16_t b_q4)
{
	return (uint8_t)((uint16_t)(b_q4 + (1u << (ZT_BLUR_FRAC_BITS - 1))) >>
			 ZT_BLUR_FRAC_BITS);
}

/* ------------------------------------------------------------------ */
/* Stage 2: gradient                                                   */
/* ------------------------------------------------------------------ */

/* Central difference of the blurred image; callers pass the clamped
 * (replicated-border) neighbours, B(x+1) - B(x-1).
 */
static inline int16_t zt_gradient(uint16_t b_next, uint16_t b_prev)
{
	return (int16_t)(b_next - b_prev);
}

/* ------------------------------------------------------------------ */
/* Stage 3: magnitude and theta                                        */
/* ------------------------------------------------------------------ */

/* tan(pi/8) in Q0.16, rounded up: the unrotated ratio never exceeds it. */
#define ZT_TAN_PI_8_Q16 27146u
/* Linear seed of 1/D on [0.5, 1): 48/17 - 32/17 D, Q1.15 (relative error 1/17).
 * 48/17 does not fit 16 bits; the subtraction wraps to the right value.
 */
#define ZT_RECIP_SEED_A 92521u
#define ZT_RECIP_SEED_B 61681u
/* atan(t) = t (A1 - u (A3 - u A5)), t in Q0.16, u = t^2 in Q0.17, result in
 * 2^-18 turn: a minimax fit on t in [0, tan(pi/8)], error 3.5e-6 rad.
 * tests/planes/fit_polar_constants.py derives these constants and checks them.
 */
#define ZT_ATAN_A1 41719u
#define ZT_ATAN_A3 6892u
#define ZT_ATAN_A5 1706u
/* sqrt(1 + t^2) = H0 + u (H1 - u H2) in Q1.15, fitted on the same range (error
 * 8e-6); each constant one unit off the rounded fit, which minimises the
 * magnitude's worst error after the truncating products (0.725 LSB, not 0.869).
 */
#define ZT_HYPOT_H0 32769u
#define ZT_HYPOT_H1 8179u
#define ZT_HYPOT_H2 906u
/* 1/sqrt(2) in Q0.16, and the factor that stands for 1 (d - 1 for d >= 1) */
#define ZT_INV_SQRT2_Q16 46341u
#define ZT_ONE_Q16 65535u
/* binary angles, 2^-16 turn */
#define ZT_ANGLE_QUARTER 16384u
#define ZT_ANGLE_HALF 32768u
#define ZT_ANGLE_EIGHTH 8192u

/* One normalisation step: if d < 2^(16 - shift), scale d and n by 2^shift. */
static inline void zt_normalize_step(uint16_t *d, uint16_t *n, unsigned int shift)
{
	/* a 16-bit limit: a 32-bit one lets GCC widen the test to 32-bit lanes */
	const uint16_t limit = (uint16_t)(1u << (16 - shift));
	const int small = *d < limit;

	*d = small ? (uint16_t)(*d << shift) : *d;
	*n = small ? (uint16_t)(*n << shift) : *n;
}

/* The state that zt_polar's first stage hands on: what a pipeline register
 * carries in the FPGA, and what the CPU backend keeps per pixel between its
 * per-stage loops over a line.
 */
struct zt_polar_state {
	uint16_t num;	/* numerator of the ratio t, normalised with den */
	uint16_t den;	/* denominator, normalised to [2^15, 2^16) (0 for g = 0) */
	uint16_t scale;	/* |g| = scale * sqrt(1 + t^2) / 4 */
	uint16_t base;	/* theta = base + a or base - a, a = atan(t) */
	uint16_t flip;	/* 0xffff: minus, 0: plus */
};

/*
 * Stage 1: fold the gradient into the first octant, 0 <= y <= x, and, above
 * pi/8, rotate it by -pi/4, so that the ratio t = num / den <= tan(pi/8):
 * t = y / x, or (x - y) / (x + y) after the rotation. Short polynomials are
 * exact enough on that range. Then normalise den to [2^15, 2^16) by four
 * conditional shifts (the FPGA's leading-zero count), num with it. Each fold
 * maps the octant's angle a to C - a or -a, so together they are base +- a.
 * Domain: |gx|, |gy| <= ZT_GRAD_MAX.
 */
static inline struct zt_polar_state zt_polar_fold(int16_t gx, int16_t gy)
{
	const uint16_t ax = (uint16_t)(gx < 0 ? -gx : gx);
	const uint16_t ay = (uint16_t)(gy < 0 ? -gy : gy);
	const int steep = ay > ax, left = gx < 0, up = gy < 0;
	const uint16_t x = steep ? ay : ax;
	const uint16_t y = steep ? ax : ay;
	const int rot = y > zt_mulhi_u16(x, ZT_TAN_PI_8_Q16);
	const uint16_t num = rot ? (uint16_t)(x - y) : y;
	const uint16_t den = rot ? (uint16_t)(x + y) : x; /* <= 8160 */
	const uint16_t den8 = (uint16_t)(den << 3);
	struct zt_polar_state f;
	uint16_t base;

	f.den = den8;
	f.num = (uint16_t)(num << 3);
	zt_normalize_step(&f.den, &f.num, 8);
	zt_normalize_step(&f.den, &f.num, 4);
	zt_normalize_step(&f.den, &f.num, 2);
	zt_normalize_step(&f.den, &f.num, 1);
	/* the rotation shrinks |g| by sqrt(2); ZT_ONE_Q16 keeps den8 - 1 */
	f.scale = zt_mulhi_u16(den8, rot ? ZT_INV_SQRT2_Q16 : ZT_ONE_Q16);
	base = rot ? (uint16_t)ZT_ANGLE_EIGHTH : 0u;
	base = steep ? (uint16_t)(ZT_ANGLE_QUARTER - base) : base;
	base = left ? (uint16_t)(ZT_ANGLE_HALF - base) : base;
	base = up ? (uint16_t)(0u - base) : base;
	f.base = base;
	f.flip = (rot ^ steep ^ left ^ up) ? 0xffffu : 0u;
	return f;
}

/* One Newton step for r = 1/D, Q1.15: r (2 - D r). */
static inline uint16_t zt_recip_step(uint16_t d, uint16_t r)
{
	return (uint16_t)(zt_mulhi_u16(r, (uint16_t)(0u - zt_mulhi_u16(d, r))) << 1);
}

/* Stage 2: t = num / den in Q0.16, by the reciprocal of D = den / 2^16 in
 * [0.5, 1): a linear seed and two Newton steps (relative error < 2^-14).
 */
static inline uint16_t zt_polar_ratio(uint16_t num, uint16_t den)
{
	uint16_t r = (uint16_t)(ZT_RECIP_SEED_A - zt_mulhi_u16(den, ZT_RECIP_SEED_B));

	r = zt_recip_step(den, r);
	r = zt_recip_step(den, r);
	/* this << 1, like u's below, keeps the next multiply's operands 16-bit
	 * typed for the vectorizer (see zt_mulhi_u16)
	 */
	return (uint16_t)(zt_mulhi_u16(num, r) << 1);
}

/* Stage 3: atan(t) and sqrt(1 + t^2) by polynomials in u = t^2, then the
 * folds undone: theta = base +- atan(t), |g| = scale * sqrt(1 + t^2).
 */
static inline void zt_polar_finish(uint16_t t, const struct zt_polar_state *f,
				   uint16_t *mag, uint16_t *theta)
{
	const uint16_t u = (uint16_t)(zt_mulhi_u16(t, t) << 1); /* Q0.17 */
	const uint16_t a18 = zt_mulhi_u16(t, (uint16_t)(ZT_ATAN_A1 -
		zt_mulhi_u16(u, (uint16_t)(ZT_ATAN_A3 - zt_mulhi_u16(u, ZT_ATAN_A5)))));
	const uint16_t a = (uint16_t)((uint16_t)(a18 + 2u) >> 2); /* 2^-16 turn */
	const uint16_t h = (uint16_t)(ZT_HYPOT_H0 +
		zt_mulhi_u16(u, (uint16_t)(ZT_HYPOT_H1 - zt_mulhi_u16(u, ZT_HYPOT_H2))));

	*theta = (uint16_t)(f->base + (uint16_t)((a ^ f->flip) - f->flip));
	*mag = (uint16_t)((uint16_t)(zt_mulhi_u16(f->scale, h) + 2u) >> 2);
}

/*
 * Polar form of the gradient, with 16-bit multiplies and adds only (no
 * division, no floating point, no tables), one datapath for both planes:
 *   theta: atan2(gy, gx) as a 16-bit binary angle (65536 == 2 pi); (0,0) -> 0.
 *   mag:   |g| in Q9.4, within 0.75 LSB of sqrt(gx^2 + gy^2), <= ZT_MAG_MAX.
 * Three stages, branch-free (selects, not jumps), so compilers vectorize each.
 */
static inline void zt_polar(int16_t gx, int16_t gy, uint16_t *mag,
			    uint16_t *theta)
{
	const struct zt_polar_state f = zt_polar_fold(gx, gy);

	zt_polar_finish(zt_polar_ratio(f.num, f.den), &f, mag, theta);
}

/* The magnitude plane alone (same datapath as zt_polar). */
static inline uint16_t zt_magnitude(int16_t gx, int16_t gy)
{
	uint16_t mag, theta;

	zt_polar(gx, gy, &mag, &theta);
	return mag;
}

/* The theta plane alone (same datapath as zt_polar). */
static inline uint16_t zt_theta(int16_t gx, int16_t gy)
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
