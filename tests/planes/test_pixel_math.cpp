// The one definition (include/zynqtag/pixel.h) against exact mathematics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <zynqtag/pixel.h>

namespace {

constexpr double kPi = 3.14159265358979323846;

// The independent reference: double-precision atan2 and hypot of the same
// integer gradient, and the bounds of docs/pixel-pipeline.md ("Accuracy").
constexpr double kThetaBoundDeg = 0.1;        // the requirement
constexpr double kThetaDocumentedDeg = 0.01;  // what pixel.h documents
constexpr double kMagBoundLsb = 1.0;          // docs/pixel-pipeline.md's bound
constexpr double kMagDocumentedLsb = 0.75;    // what pixel.h documents

// theta's error in units of 65536 per turn, wrapped (the angle wraps).
double theta_error(uint16_t theta, int32_t gx, int32_t gy) {
    double exact = std::atan2(double(gy), double(gx)) * 65536.0 / (2 * kPi);
    if (exact < 0)
        exact += 65536.0;
    const double err = std::fabs(theta - exact);
    return std::fmin(err, 65536.0 - err);
}

double mag_error(uint16_t mag, int32_t gx, int32_t gy) {
    return std::fabs(mag - std::hypot(double(gx), double(gy)));
}

// Every gradient pair the format can produce, gx and gy in [-4080, 4080],
// through zt_polar (the datapath of every backend), both planes at once.
TEST(PixelMath, PolarWithinDocumentedBoundsExhaustive) {
    double worst_t = 0, worst_m = 0;
    int32_t wt_gx = 0, wt_gy = 0, wm_gx = 0, wm_gy = 0;
    long rounded = 0, total = 0;
    uint16_t largest = 0;
    for (int32_t gy = -ZT_GRAD_MAX; gy <= ZT_GRAD_MAX; ++gy) {
        for (int32_t gx = -ZT_GRAD_MAX; gx <= ZT_GRAD_MAX; ++gx) {
            uint16_t m, t;
            zt_polar(static_cast<int16_t>(gx), static_cast<int16_t>(gy), &m, &t);
            ++total;
            const double em = mag_error(m, gx, gy);
            if (em > worst_m) {
                worst_m = em;
                wm_gx = gx;
                wm_gy = gy;
            }
            rounded += m == static_cast<uint16_t>(std::floor(std::hypot(gx, gy) + 0.5));
            largest = std::max(largest, m);
            if (gx == 0 && gy == 0) {
                EXPECT_EQ(t, 0);
                EXPECT_EQ(m, 0);
                continue;
            }
            const double et = theta_error(t, gx, gy);
            if (et > worst_t) {
                worst_t = et;
                wt_gx = gx;
                wt_gy = gy;
            }
        }
    }
    const double worst_deg = worst_t * 360.0 / 65536.0;
    std::printf("theta: worst error %.5f deg (%.3f units) at gx=%d gy=%d over %ld pairs\n",
                worst_deg, worst_t, wt_gx, wt_gy, total);
    std::printf("magnitude: worst error %.4f LSB at gx=%d gy=%d; %.3f%% equal to round(hypot)\n",
                worst_m, wm_gx, wm_gy, 100.0 * rounded / total);
    EXPECT_EQ(total, long(2 * ZT_GRAD_MAX + 1) * (2 * ZT_GRAD_MAX + 1));
    EXPECT_LE(worst_deg, kThetaBoundDeg);
    EXPECT_LE(worst_deg, kThetaDocumentedDeg);
    EXPECT_LE(worst_m, kMagBoundLsb);
    EXPECT_LE(worst_m, kMagDocumentedLsb);
    EXPECT_EQ(largest, ZT_MAG_MAX);
}

// The one-plane forms (the reference backend uses them) against the same
// reference, on a grid that reaches the corners and both axes.
TEST(PixelMath, SinglePlaneFormsWithinDocumentedBounds) {
    double worst_t = 0, worst_m = 0;
    for (int32_t gy = -ZT_GRAD_MAX; gy <= ZT_GRAD_MAX; gy += 5)
        for (int32_t gx = -ZT_GRAD_MAX; gx <= ZT_GRAD_MAX; gx += 3) {
            const auto x = static_cast<int16_t>(gx), y = static_cast<int16_t>(gy);
            worst_m = std::fmax(worst_m, mag_error(zt_magnitude(x, y), gx, gy));
            if (gx != 0 || gy != 0)
                worst_t = std::fmax(worst_t, theta_error(zt_theta(x, y), gx, gy));
        }
    EXPECT_LE(worst_t * 360.0 / 65536.0, kThetaDocumentedDeg);
    EXPECT_LE(worst_m, kMagDocumentedLsb);
    EXPECT_EQ(zt_magnitude(ZT_GRAD_MAX, ZT_GRAD_MAX), ZT_MAG_MAX);
    EXPECT_EQ(zt_theta(0, 0), 0);
}

TEST(PixelMath, ThetaQuadrants) {
    // +y is down the image: (0, 100) is a quarter turn. Within 6 units (0.033 deg).
    const int32_t cases[][3] = {{100, 0, 0},      {0, 100, 16384},  {-100, 0, 32768},
                                {0, -100, 49152}, {100, 100, 8192}, {-4080, -4080, 40960},
                                {4080, -1, 65535}};
    for (const auto& c : cases) {
        int d = zt_theta(c[0], c[1]) - c[2];
        d = (d + 98304) % 65536 - 32768;  // wrap into [-32768, 32768)
        EXPECT_LE(std::abs(d), 6) << c[0] << "," << c[1];
    }
    EXPECT_EQ(zt_theta(0, 0), 0);
    EXPECT_EQ(zt_magnitude(0, 0), 0);
    EXPECT_EQ(zt_magnitude(4080, 4080), ZT_MAG_MAX);
}

TEST(PixelMath, BlurCoefficientsAreANormalisedGaussian) {
    for (uint32_t s = 0; s <= ZT_SIGMA_MAX_CENTI + 50; s += 5) {
        zt_blur_coefs k;
        zt_blur_coefs_from_sigma(s, &k);
        EXPECT_EQ(k.c[0] + 2 * (k.c[1] + k.c[2] + k.c[3]), 1024) << "sigma " << s;
        EXPECT_GE(k.c[0], k.c[1]);
        EXPECT_GE(k.c[1], k.c[2]);
        EXPECT_GE(k.c[2], k.c[3]);
        EXPECT_TRUE(zt_blur_coefs_valid(&k)) << "sigma " << s;
        EXPECT_GE(k.c[0], 222) << "sigma " << s;  // as pixel.h and docs/hls.md state
        const double sigma = std::fmin(s, ZT_SIGMA_MAX_CENTI) / 100.0;
        if (sigma == 0) {
            EXPECT_EQ(k.c[0], 1024);
            continue;
        }
        double w[4], sum = 0;
        for (int i = 0; i < 4; ++i) {
            w[i] = std::exp(-i * i / (2 * sigma * sigma));
            sum += i ? 2 * w[i] : w[i];
        }
        for (int i = 1; i < 4; ++i)
            EXPECT_NEAR(k.c[i], 1024 * w[i] / sum, 1.0) << "sigma " << sigma << " tap " << i;
        EXPECT_NEAR(k.c[0], 1024 * w[0] / sum, 3.0) << "sigma " << sigma;
    }
}

TEST(PixelMath, CoefficientSetsOutsideTheDatapathAreInvalid) {
    zt_blur_coefs k = {{ZT_COEF_CENTRE_MIN - 2, (ZT_COEF_ONE - ZT_COEF_CENTRE_MIN + 2) / 2, 0, 0}};
    EXPECT_FALSE(zt_blur_coefs_valid(&k));  // centre below the minimum
    k = {{0, 512, 0, 0}};
    EXPECT_FALSE(zt_blur_coefs_valid(&k));  // 512 << 6 wraps int16
    k = {{1024, 1, 0, 0}};
    EXPECT_FALSE(zt_blur_coefs_valid(&k));  // gain above 1
    k = {{1024, 0, 0, 0}};
    EXPECT_TRUE(zt_blur_coefs_valid(&k));  // sigma 0
}

TEST(PixelMath, DefaultSigmaCoefficients) {
    zt_blur_coefs k;
    zt_blur_coefs_from_sigma(ZT_SIGMA_DEFAULT_CENTI, &k);
    std::printf("sigma 0.80: c = {%u, %u, %u, %u} / 1024\n", k.c[0], k.c[1], k.c[2], k.c[3]);
    // exp(-9 / 1.28) / 2.005 * 1024 = 0.45: the outer tap rounds to zero at 0.8,
    // and first matters from sigma 0.87 (checked against floats above).
    EXPECT_GT(k.c[2], 0);
    EXPECT_EQ(k.c[3], 0);
}

TEST(PixelMath, BlurOfFlatImageIsExact) {
    for (uint32_t s : {0u, 80u, 200u}) {
        zt_blur_coefs k;
        zt_blur_coefs_from_sigma(s, &k);
        for (uint32_t p : {0u, 1u, 127u, 255u}) {
            int16_t col[ZT_BLUR_TAPS], row[ZT_BLUR_TAPS];
            for (auto& v : col)
                v = zt_blur_pixel(static_cast<uint8_t>(p));
            const int16_t vertical = zt_blur_tap7(col, &k);
            for (auto& v : row)
                v = vertical;
            const uint16_t b = zt_blur_finish(zt_blur_tap7(row, &k));
            EXPECT_EQ(b, p << ZT_BLUR_FRAC_BITS);
            EXPECT_EQ(zt_blur_to_u8(b), p);
        }
    }
}

// Every window of the values where a pass is nearest its limits (the floors can
// only push a result down, and only when the centre is small): the passes stay
// in range, and each is within 3 units (3/64 gray level) of the exact weighted sum.
TEST(PixelMath, BlurPassesStayInRangeAndNearExact) {
    const int16_t edge[] = {0, 1, 2, 3, 16317, 16318, 16319, 16320};
    constexpr int kValues = sizeof(edge) / sizeof(edge[0]);
    std::vector<zt_blur_coefs> sets;
    for (uint32_t s : {0u, 50u, 80u, 120u, 200u}) {
        zt_blur_coefs k;
        zt_blur_coefs_from_sigma(s, &k);
        sets.push_back(k);
    }
    // the valid sets with the smallest centre tap, all side weight on one tap
    for (int tap = 1; tap <= 3; ++tap) {
        zt_blur_coefs k{};
        k.c[0] = ZT_COEF_CENTRE_MIN;
        k.c[tap] = (ZT_COEF_ONE - ZT_COEF_CENTRE_MIN) / 2;
        ASSERT_TRUE(zt_blur_coefs_valid(&k));
        sets.push_back(k);
    }
    for (const zt_blur_coefs& k : sets) {
        int lowest = 1 << 20, highest = -(1 << 20);
        double worst = 0;
        int index[ZT_BLUR_TAPS] = {};
        for (long n = 0;; ++n) {
            int16_t t[ZT_BLUR_TAPS];
            double exact = 0;
            for (int i = 0; i < ZT_BLUR_TAPS; ++i) {
                t[i] = edge[index[i]];
                exact += k.c[i < 3 ? 3 - i : i - 3] * double(t[i]) / 1024.0;
            }
            const int16_t v = zt_blur_tap7(t, &k);
            lowest = std::min<int>(lowest, v);
            highest = std::max<int>(highest, v);
            worst = std::fmax(worst, std::fabs(v - exact));
            const uint16_t b = zt_blur_finish(v);
            ASSERT_LE(b, ZT_BLUR_MAX);
            int i = 0;
            while (i < ZT_BLUR_TAPS && ++index[i] == kValues)
                index[i++] = 0;
            if (i == ZT_BLUR_TAPS)
                break;
        }
        std::printf("c = {%u, %u, %u, %u}: pass results %d..%d, worst %.3f units from exact\n",
                    k.c[0], k.c[1], k.c[2], k.c[3], lowest, highest, worst);
        EXPECT_GE(lowest, -2);  // the most zt_blur_finish absorbs
        EXPECT_LE(highest, 16320);
        EXPECT_LT(worst, 3.0);
    }
    // On pixels (the vertical pass) the result never goes below zero.
    for (const zt_blur_coefs& k : sets) {
        for (int centre = 0; centre < 256; ++centre)
            for (int side : {0, 255}) {
                int16_t t[ZT_BLUR_TAPS];
                for (int i = 0; i < ZT_BLUR_TAPS; ++i)
                    t[i] = zt_blur_pixel(static_cast<uint8_t>(i == 3 ? centre : side));
                EXPECT_GE(zt_blur_tap7(t, &k), 0);
                EXPECT_LE(zt_blur_tap7(t, &k), 16320);
            }
    }
}

}  // namespace
