// libFuzzer target: raw gray input (zynqtag-planes --gray-raw WxH FILE).
// The first line of the input is the size string, the rest the file's bytes,
// through zt::read_gray_raw. A bad size must end in zt::InvalidArgument, a
// short file in zt::IoError; an accepted frame has the size asked for and
// holds the file's first W*H bytes; then the CPU planes of it are computed.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/error.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const char* p = reinterpret_cast<const char*>(data);
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', size));
    const std::size_t spec_len = nl ? static_cast<std::size_t>(nl - p) : size;
    const std::string spec(p, spec_len);
    const std::string body = nl ? std::string(nl + 1, size - spec_len - 1) : std::string();
    std::istringstream in(body);
    try {
        const zt::Image<uint8_t> img = zt::read_gray_raw(in, spec, "fuzz.raw");
        const int w = img.width(), h = img.height();
        if (w < ZT_MIN_WIDTH || w > ZT_MAX_WIDTH || h < ZT_MIN_HEIGHT || h > ZT_MAX_HEIGHT ||
            body.size() < static_cast<std::size_t>(w) * h)
            std::abort();
        for (int y = 0; y < h; ++y)
            if (std::memcmp(img.view().row(y), body.data() + static_cast<std::size_t>(y) * w,
                            static_cast<std::size_t>(w)) != 0)
                std::abort();
        zt::PlaneSet planes;
        planes.resize(w, h);
        zt::CpuPlanes cpu;
        cpu.compute(img.view(), zt::blur_coefs_for_sigma(0.8), planes.out());
    } catch (const zt::InvalidArgument&) {
    } catch (const zt::IoError&) {
    }
    return 0;
}
