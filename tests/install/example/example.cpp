// The accelerator as flight software uses it: auto backend (the FPGA core when
// the zynqtag device is there, else the CPU), one synchronous frame, then a
// pipelined run; checked against the library's reference implementation.
#include <cstdio>
#include <cstring>

#include <linux/zynqtag.h>
#include <zynqtag/accel.hpp>
#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/error.hpp>

int main() {
    try {
        zt::AccelConfig cfg;  // auto, 640x480, sigma 0.8, all planes, 2 in flight
        auto acc = zt::Accelerator::open(cfg);
        std::printf("accelerator: %s\n", acc->description().c_str());

        zt::Image<uint8_t> frame(cfg.width, cfg.height);
        for (int y = 0; y < cfg.height; ++y)
            for (int x = 0; x < cfg.width; ++x)
                frame.view().at(x, y) = static_cast<uint8_t>(((x / 32 + y / 32) & 1) ? 200 : 30);

        zt::PlaneSet want;
        want.resize(cfg.width, cfg.height);
        zt::planes_reference(frame.view(), zt::blur_coefs_for_sigma(cfg.sigma_centi / 100.0),
                             want.out());

        zt::PlaneSet got;
        got.resize(cfg.width, cfg.height);
        acc->process(frame.view(), got.out());
        for (int y = 0; y < cfg.height; ++y)
            if (std::memcmp(got.mag.view().row(y), want.mag.view().row(y), 2 * cfg.width) ||
                std::memcmp(got.theta.view().row(y), want.theta.view().row(y), 2 * cfg.width)) {
                std::printf("FAIL: line %d differs from the reference\n", y);
                return 1;
            }

        for (uint64_t i = 0; i < 2; ++i)
            acc->queue(frame.view(), i);
        for (uint64_t i = 0; i < 2; ++i) {
            auto out = acc->dequeue(-1);
            if (!out || out->cookie() != i) {
                std::printf("FAIL: pipelined frame %llu\n", static_cast<unsigned long long>(i));
                return 1;
            }
        }
        std::printf("PASS: %llu frames, format %s\n",
                    static_cast<unsigned long long>(acc->stats().frames),
                    V4L2_PIX_FMT_ZT_MAGTHETA == v4l2_fourcc('Z', 'T', 'M', 'T') ? "ZTMT" : "?");
        return 0;
    } catch (const zt::Error& e) {
        std::printf("FAIL: %s\n", e.what());
        return 1;
    }
}
