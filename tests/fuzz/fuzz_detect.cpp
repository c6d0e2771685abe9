// libFuzzer target: random planes and random images through the detector. The
// first bytes choose the frame size, the family set and the path (planes given
// directly, or the detector's own CPU planes from an image); the rest fill the
// pixels. Finds crashes, sanitizer errors and (with -timeout) runaway inputs.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>

namespace {

struct Detectors {
    std::unique_ptr<zt::Detector> plain, many;
    Detectors() {
        plain = std::make_unique<zt::Detector>(std::vector<std::string>{"tag36h11"});
        zt::DetectorParams p;
        p.threads = 2;
        p.max_hamming = 3;
        p.debug = true;
        many = std::make_unique<zt::Detector>(
            std::vector<std::string>{"tag16h5", "tagStandard41h12", "tagCircle21h7"}, p);
    }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static Detectors d;
    if (size < 4)
        return 0;
    const int w = 16 + data[0] % 113;
    const int h = 16 + data[1] % 113;
    const uint8_t mode = data[2];
    data += 3;
    size -= 3;
    const size_t n = static_cast<size_t>(w) * h;
    std::vector<uint8_t> gray(n);
    std::vector<uint16_t> mag(n), theta(n);
    // the input repeats over the frame; images get a coarse upscale so that
    // structure (edges, squares) appears, not just noise
    for (size_t i = 0; i < n; i++) {
        const int x = static_cast<int>(i % w), y = static_cast<int>(i / w);
        const size_t k = (mode & 4) ? static_cast<size_t>((y / 4) * ((w + 3) / 4) + x / 4) : i;
        gray[i] = data[k % size];
        mag[i] =
            static_cast<uint16_t>((data[(2 * k) % size] | data[(2 * k + 1) % size] << 8) % 5771);
        theta[i] = static_cast<uint16_t>(data[(3 * k) % size] << 8 | data[(3 * k + 2) % size]);
    }
    zt::Detector& det = (mode & 1) ? *d.many : *d.plain;
    const zt::GrayView g{gray.data(), w, h, w};
    if (mode & 2) {
        zt::PlanesIn in;
        in.mag = {mag.data(), w, h, static_cast<std::ptrdiff_t>(2 * w)};
        in.theta = {theta.data(), w, h, static_cast<std::ptrdiff_t>(2 * w)};
        in.blur = g;
        det.detect((mode & 8) ? zt::GrayView{} : g, in);
    } else {
        det.detect(g);
    }
    return 0;
}
