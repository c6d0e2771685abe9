// The optimized CPU backend against the reference, to the bit.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/error.hpp>

namespace {

// A frame with a stride larger than its width; the padding holds noise that
// must never leak into the result.
struct Frame {
    int w, h;
    std::ptrdiff_t stride;
    std::vector<uint8_t> data;
    zt::GrayView view() const { return {data.data(), w, h, stride}; }
};

Frame random_frame(int w, int h, std::ptrdiff_t extra, std::mt19937& rng, int kind) {
    Frame f{w, h, w + extra, {}};
    f.data.resize(static_cast<std::size_t>(f.stride) * h);
    std::uniform_int_distribution<int> byte(0, 255);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < f.stride; ++x) {
            uint8_t v;
            if (kind == 0)  // noise: every gradient size and direction
                v = static_cast<uint8_t>(byte(rng));
            else if (kind == 1)  // black/white squares, as tags are
                v = ((x / 5 + y / 7) & 1) ? 250 : 10;
            else  // extremes only: the largest gradients
                v = byte(rng) > 127 ? 255 : 0;
            f.data[static_cast<std::size_t>(y) * f.stride + x] = v;
        }
    return f;
}

// Planes with strides padded by `extra` bytes, filled with a canary.
struct Out {
    std::vector<uint8_t> blur;
    std::vector<uint16_t> mag, theta;
    std::ptrdiff_t s8, s16;
    zt::PlanesOut planes;
    Out(int w, int h, int extra, unsigned mask) {
        s8 = w + extra;
        s16 = 2 * (w + extra);
        blur.assign(static_cast<std::size_t>(s8) * h, 0xa5);
        mag.assign(static_cast<std::size_t>(w + extra) * h, 0xa5a5);
        theta.assign(static_cast<std::size_t>(w + extra) * h, 0xa5a5);
        if (mask & 1)
            planes.blur = {blur.data(), w, h, s8};
        if (mask & 2)
            planes.mag = {mag.data(), w, h, s16};
        if (mask & 4)
            planes.theta = {theta.data(), w, h, s16};
    }
};

TEST(CpuBackends, OptimizedEqualsReferenceOnRandomFrames) {
    std::mt19937 rng(2026);
    const int sizes[][2] = {{16, 16},   {17, 16},   {16, 19},  {31, 33},   {64, 48},
                            {99, 101},  {640, 480}, {641, 23}, {127, 255}, {333, 17},
                            {2048, 16}, {3256, 21}, {4103, 17}};  // the CPU path has no 2048 limit
    zt::CpuPlanes fast;  // one object across sizes: its scratch must follow size changes
    int checked = 0;
    for (const auto& sz : sizes) {
        for (int kind = 0; kind < 3; ++kind) {
            for (uint32_t sigma : {0u, 80u, 137u, 200u}) {
                const int extra = (checked % 3) * 13;
                Frame f = random_frame(sz[0], sz[1], extra, rng, kind);
                zt_blur_coefs k;
                zt_blur_coefs_from_sigma(sigma, &k);
                Out ref(sz[0], sz[1], extra, 7), opt(sz[0], sz[1], extra, 7);
                zt::planes_reference(f.view(), k, ref.planes);
                fast.compute(f.view(), k, opt.planes);
                ASSERT_EQ(ref.blur, opt.blur) << sz[0] << "x" << sz[1] << " sigma " << sigma;
                ASSERT_EQ(ref.mag, opt.mag) << sz[0] << "x" << sz[1] << " sigma " << sigma;
                ASSERT_EQ(ref.theta, opt.theta) << sz[0] << "x" << sz[1] << " sigma " << sigma;
                ++checked;
            }
        }
    }
    EXPECT_EQ(checked, 13 * 3 * 4);
}

TEST(CpuBackends, LargestFrame) {
    std::mt19937 rng(7);
    Frame f = random_frame(ZT_MAX_WIDTH, ZT_MAX_HEIGHT, 8, rng, 0);
    zt_blur_coefs k;
    zt_blur_coefs_from_sigma(ZT_SIGMA_DEFAULT_CENTI, &k);
    Out ref(f.w, f.h, 8, 7), opt(f.w, f.h, 8, 7);
    zt::planes_reference(f.view(), k, ref.planes);
    zt::CpuPlanes().compute(f.view(), k, opt.planes);
    EXPECT_TRUE(ref.blur == opt.blur && ref.mag == opt.mag && ref.theta == opt.theta);
}

TEST(CpuBackends, BandsEqualWholeFrame) {
    std::mt19937 rng(3);
    Frame f = random_frame(200, 150, 0, rng, 0);
    zt_blur_coefs k;
    zt_blur_coefs_from_sigma(80, &k);
    Out whole(200, 150, 0, 7), bands(200, 150, 0, 7);
    zt::CpuPlanes().compute(f.view(), k, whole.planes);
    zt::CpuPlanes worker;
    for (int y0 = 0; y0 < 150; y0 += 37)
        worker.compute_rows(f.view(), k, bands.planes, y0, std::min(150, y0 + 37));
    EXPECT_EQ(whole.blur, bands.blur);
    EXPECT_EQ(whole.mag, bands.mag);
    EXPECT_EQ(whole.theta, bands.theta);
}

TEST(CpuBackends, DisabledPlanesAndPaddingStayUntouched) {
    std::mt19937 rng(5);
    Frame f = random_frame(50, 40, 6, rng, 0);
    zt_blur_coefs k;
    zt_blur_coefs_from_sigma(80, &k);
    Out all(50, 40, 6, 7);
    zt::planes_reference(f.view(), k, all.planes);
    for (unsigned mask = 0; mask < 8; ++mask) {
        for (int impl = 0; impl < 2; ++impl) {
            Out o(50, 40, 6, mask);
            if (impl)
                zt::CpuPlanes().compute(f.view(), k, o.planes);
            else
                zt::planes_reference(f.view(), k, o.planes);
            for (int y = 0; y < 40; ++y)
                for (int x = 0; x < 56; ++x) {
                    const std::size_t i = static_cast<std::size_t>(y) * 56 + x;
                    const bool in_line = x < 50;
                    EXPECT_EQ(o.blur[i], (mask & 1) && in_line ? all.blur[i] : 0xa5);
                    EXPECT_EQ(o.mag[i], (mask & 2) && in_line ? all.mag[i] : 0xa5a5);
                    EXPECT_EQ(o.theta[i], (mask & 4) && in_line ? all.theta[i] : 0xa5a5);
                }
        }
    }
}

TEST(CpuBackends, SigmaZeroPassesPixelsThrough) {
    std::mt19937 rng(11);
    Frame f = random_frame(64, 32, 0, rng, 0);
    Out o(64, 32, 0, 1);
    zt::CpuPlanes().compute(f.view(), zt::blur_coefs_for_sigma(0.0), o.planes);
    EXPECT_EQ(o.blur, f.data);
}

TEST(CpuBackends, BadArgumentsAreRejected) {
    std::vector<uint8_t> px(64 * 64, 0);
    std::vector<uint16_t> p16(64 * 64);
    zt::CpuPlanes fast;
    const zt_blur_coefs k = zt::blur_coefs_for_sigma(0.8);
    auto run = [&](zt::GrayView in, zt::PlanesOut out) { fast.compute(in, k, out); };
    zt::PlanesOut ok;
    ok.mag = {p16.data(), 64, 64, 128};
    EXPECT_NO_THROW(run({px.data(), 64, 64, 64}, ok));
    EXPECT_THROW(run({px.data(), 15, 64, 64}, {}), zt::InvalidArgument);     // too narrow
    EXPECT_THROW(run({px.data(), 64, 65536, 64}, {}), zt::InvalidArgument);  // too tall
    EXPECT_THROW(run({px.data(), 20000, 20000, 20000}, {}),
                 zt::InvalidArgument);                                    // more than kCpuMaxPixels
    EXPECT_THROW(run({px.data(), 64, 64, 63}, {}), zt::InvalidArgument);  // stride < width
    EXPECT_THROW(run({nullptr, 64, 64, 64}, {}), zt::InvalidArgument);    // no data
    zt::PlanesOut small_stride;
    small_stride.mag = {p16.data(), 64, 64, 64};  // needs 128 bytes per line
    EXPECT_THROW(run({px.data(), 64, 64, 64}, small_stride), zt::InvalidArgument);
    zt::PlanesOut wrong_size;
    wrong_size.theta = {p16.data(), 32, 64, 128};
    EXPECT_THROW(run({px.data(), 64, 64, 64}, wrong_size), zt::InvalidArgument);
    EXPECT_THROW(zt::blur_coefs_for_sigma(-0.1), zt::InvalidArgument);
    EXPECT_THROW(zt::blur_coefs_for_sigma(2.5), zt::InvalidArgument);
    // unit gain, but outside the datapath's range: refused, as the core refuses it
    const zt_blur_coefs side512 = {{0, 512, 0, 0}}, gain = {{513, 255, 1, 0}};
    for (const zt_blur_coefs& bad : {side512, gain}) {
        EXPECT_THROW(fast.compute({px.data(), 64, 64, 64}, bad, ok), zt::InvalidArgument);
        EXPECT_THROW(zt::planes_reference({px.data(), 64, 64, 64}, bad, ok), zt::InvalidArgument);
    }
    try {
        run({px.data(), 64, 64, 63}, {});
    } catch (const zt::InvalidArgument& e) {
        EXPECT_NE(std::strstr(e.what(), "stride 63"), nullptr) << e.what();
    }
}

}  // namespace
