// libFuzzer target: camera JPEG frames (MJPEG / JPEG capture) through
// zt::JpegGrayDecoder into a 64x48 frame (the seeds' size), one decoder for
// every input as a camera source keeps one. Whatever the bytes, decode()
// returns (no crash, no leak, no read past the input), and the same input
// decoded again gives the same answer and, when accepted, the same pixels:
// nothing of a refused frame is left in the decoder's reused memory.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <zynqtag/jpeg_gray.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static zt::JpegGrayDecoder dec;
    static zt::Image<uint8_t> a(64, 48), b(64, 48);
    // the input in a buffer of its own size, so ASan sees any read past it
    std::vector<uint8_t> in(data, data + size);
    const bool ok = dec.decode(in.data(), in.size(), a.view());
    if (!ok && dec.reason()[0] == '\0')
        std::abort();  // a refusal always says why
    if (dec.decode(in.data(), in.size(), b.view()) != ok)
        std::abort();
    if (ok)
        for (int y = 0; y < 48; ++y)
            if (std::memcmp(a.view().row(y), b.view().row(y), 64) != 0)
                std::abort();
    return 0;
}
