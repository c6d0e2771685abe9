// zt_planes_selfcheck: optimized CPU backend vs reference on random frames,
// without test frameworks, so it also runs cross-built (armhf, NEON) under
// qemu-arm. Prints one checksum line per frame of a fixed sequence; the host
// test compares the armhf lines with the host's, so both targets agree to the bit.
#include <cstdio>
#include <random>
#include <vector>

#include <zynqtag/cpu_planes.hpp>

int main() {
    std::mt19937 rng(42);
    const int sizes[][2] = {{16, 16}, {37, 29}, {640, 480}, {333, 70}};
    int failures = 0;
    zt::CpuPlanes fast;
    for (const auto& sz : sizes) {
        const int w = sz[0], h = sz[1];
        std::vector<uint8_t> img(static_cast<std::size_t>(w + 5) * h);
        for (auto& p : img)
            p = static_cast<uint8_t>(rng() & 0xff);
        const zt::GrayView in{img.data(), w, h, w + 5};
        zt::PlaneSet ref, opt;
        ref.resize(w, h);
        opt.resize(w, h);
        const zt_blur_coefs k = zt::blur_coefs_for_sigma(0.8);
        zt::planes_reference(in, k, ref.out());
        fast.compute(in, k, opt.out());
        uint32_t sum = 2166136261u;  // FNV-1a over the three planes
        bool same = true;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const uint32_t v[3] = {ref.blur.view().at(x, y), ref.mag.view().at(x, y),
                                       ref.theta.view().at(x, y)};
                same = same && v[0] == opt.blur.view().at(x, y) &&
                       v[1] == opt.mag.view().at(x, y) && v[2] == opt.theta.view().at(x, y);
                for (uint32_t c : v)
                    sum = (sum ^ c) * 16777619u;
            }
        std::printf("%dx%d %08x %s\n", w, h, sum, same ? "same" : "DIFFERENT");
        failures += !same;
    }
    return failures ? 1 : 0;
}
