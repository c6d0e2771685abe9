// The CPU backend of the pixel front: blurred, magnitude and theta planes from
// an 8-bit gray frame, bit-exact with the FPGA core because both compute
// through include/zynqtag/pixel.h.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include <zynqtag/export.h>
#include <zynqtag/pixel.h>
#include <zynqtag/image.hpp>

namespace zt {

// Blur coefficients for a sigma in pixels (0 = no blur), as the driver and
// the core use them. Throws InvalidArgument outside 0..2.0.
ZT_EXPORT zt_blur_coefs blur_coefs_for_sigma(double sigma);

// Throws InvalidArgument unless pixel.h's datapath is defined for the set
// (zt_blur_coefs_valid), as the FPGA core refuses other sets.
ZT_EXPORT void check_blur_coefs(const zt_blur_coefs& k);

// Frame sizes of the CPU path (these planes and zt::Detector): from
// ZT_MIN_WIDTH x ZT_MIN_HEIGHT (16 x 16, the blur window's frame) up to
// kCpuMaxSide on a side and kCpuMaxPixels in all. The FPGA core's own limit
// (ZT_MAX_WIDTH x ZT_MAX_HEIGHT, 2048 x 2048, its line buffers) does not
// apply here; the accelerator's auto backend uses the CPU for larger frames.
// kCpuMaxSide: the detector packs pixel coordinates in 16 bits; kCpuMaxPixels
// (268 Mpixels, 16384 x 16384): its 32-bit edge numbers, with room to spare.
constexpr int kCpuMaxSide = 65535;
constexpr long long kCpuMaxPixels = 1LL << 28;

// Throws InvalidArgument unless the size is within the CPU path's limits.
ZT_EXPORT void check_cpu_frame_size(int width, int height);

// Throws InvalidArgument unless the frame and every non-empty output plane
// have the same size within the CPU path's limits and strides that hold a line.
ZT_EXPORT void check_planes_args(const GrayView& in, const PlanesOut& out);

// "WxH" (e.g. --gray-raw 640x480): decimal sizes within the CPU path's limits
// (check_cpu_frame_size), nothing else. Throws InvalidArgument.
ZT_EXPORT void parse_frame_size(const std::string& spec, int& width, int& height);

// A raw 8-bit gray frame of `size` ("WxH", as parse_frame_size) from the first
// W*H bytes of `in` (further bytes are left unread). Throws InvalidArgument for
// the size and IoError, naming `name`, when `in` ends sooner.
ZT_EXPORT Image<uint8_t> read_gray_raw(std::istream& in, const std::string& size,
                                       const std::string& name);

// The plain reference: reads like docs/pixel-pipeline.md, one pixel at a time.
ZT_EXPORT void planes_reference(const GrayView& in, const zt_blur_coefs& k, const PlanesOut& out);

// The optimized backend: same result to the bit. Holds its scratch lines, so
// after the first frame of a given width it makes no heap allocation. One
// object per thread; compute_rows lets a worker pool split a frame in bands.
class ZT_EXPORT CpuPlanes {
  public:
    void compute(const GrayView& in, const zt_blur_coefs& k, const PlanesOut& out);
    // Rows [y0, y1) of the output; the caller checks the arguments once.
    void compute_rows(const GrayView& in, const zt_blur_coefs& k, const PlanesOut& out, int y0,
                      int y1);

  private:
    // One line of zt_polar's state between its stages (pixel.h), for the
    // per-stage loops; `unused` takes a plane the caller did not ask for.
    struct PolarLines {
        std::vector<uint16_t> num, den, scale, base, flip, t, unused;
        void resize(std::size_t w);
    };
    PolarLines polar_;
    std::vector<int16_t> vsum_;   // one line after the vertical pass (Q8.6), with border columns
    std::vector<uint16_t> blur_;  // three lines of Q8.4 blurred values (rolling)
};

}  // namespace zt
