// JPEG frames (V4L2 MJPEG / JPEG, the only formats of many USB webcams at
// 720p and 1080p) decoded to 8-bit gray with libjpeg-turbo: the luma alone
// (out_color_space JCS_GRAYSCALE: no chroma upsampling, no colour
// conversion), at full size, straight into the caller's frame.
//
// One decompressor for the decoder's life, and its working memory in an arena
// kept between frames: once a first frame of a size has been decoded, the
// next ones of that size make no heap allocation (baseline JPEG, which is what
// cameras send; progressive files still allocate inside libjpeg).
//
// Bad data never throws and never ends the caller's stream: libjpeg's fatal
// errors come back by longjmp, and its warnings (premature end of data,
// corrupt entropy data, extraneous bytes) are failures too, since libjpeg
// would otherwise fill the missing part with grey; decode() then returns
// false and reason() says why.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include <zynqtag/export.h>
#include <zynqtag/image.hpp>

namespace zt {

class ZT_EXPORT JpegGrayDecoder {
  public:
    // Throws InvalidArgument when libzynqtag was built without libjpeg-turbo.
    JpegGrayDecoder();
    ~JpegGrayDecoder();
    JpegGrayDecoder(const JpegGrayDecoder&) = delete;
    JpegGrayDecoder& operator=(const JpegGrayDecoder&) = delete;

    // This build decodes JPEG (it was built with libjpeg-turbo).
    static bool available();

    // Decodes the JPEG of size bytes at data into out, whose width and height
    // must be the image's. False: corrupt, truncated, another size or a kind
    // libjpeg cannot give as gray; out may then be partly written.
    bool decode(const uint8_t* data, std::size_t size, Plane8 out);

    // Why the last decode() failed ("" after a success).
    const char* reason() const;
    uint64_t decoded() const;  // frames decoded
    uint64_t failed() const;   // frames refused

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace zt
