// A V4L2 capture device as the frame source of an Accelerator, by DMABUF.
//
// The camera allocates its buffers (MMAP) and exports them (VIDIOC_EXPBUF).
// When the luma plane already is a GREY image (GREY; NV12 / NV12M, whose Y
// plane comes first) the exported dmabuf goes to the accelerator as it is;
// YUYV interleaves luma with chroma, so its luma is extracted into a copy
// (counted in conversions()). MJPEG / JPEG frames (webcams that offer
// nothing else at 720p or 1080p) are decoded to gray into a copy the same way
// (zt::JpegGrayDecoder); a corrupt or truncated one is given back to the
// camera, counted in corrupt() with its reason, and the next frame taken.
// Single- and multi-planar capture both work.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <zynqtag/export.h>
#include <zynqtag/accel.hpp>
#include <zynqtag/image.hpp>

namespace zt {

struct ZT_EXPORT CaptureConfig {
    std::string device;  // "/dev/videoN"; empty: the first video capture node
    int width = 640;
    int height = 480;
    // V4L2 fourcc to ask for; 0: choose_capture_format() on what the device
    // offers (GREY, NV12, NV12M, YUYV; MJPEG or JPEG only when none of them
    // comes at the asked size).
    uint32_t fourcc = 0;
    int buffers = 4;
    int timeout_ms = 2000;
};

struct ZT_EXPORT CaptureFrame {
    int index = -1;  // camera buffer index
    uint32_t sequence = 0;
    // The buffer's timestamp (VIDIOC_DQBUF), microseconds: CLOCK_MONOTONIC when
    // monotonic is set (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC; drivers take it when
    // the frame's first line arrives or at the end of its exposure).
    uint64_t timestamp_us = 0;
    bool monotonic = false;
    bool in_place = false;  // dmabuf holds the luma as a GREY frame
    DmabufFrame dmabuf;     // the luma in the exported buffer (when in_place)
    GrayView luma;          // CPU view of the luma (mapped, or the extracted copy)
};

// One format of a capture device and the frame sizes it lists for it
// (VIDIOC_ENUM_FMT, VIDIOC_ENUM_FRAMESIZES).
struct ZT_EXPORT CaptureOffer {
    struct Sizes {  // a discrete size has min == max
        int min_w = 0, max_w = 0, step_w = 1;
        int min_h = 0, max_h = 0, step_h = 1;
    };
    uint32_t fourcc = 0;
    std::vector<Sizes> sizes;  // empty: the driver lists none (any size may do)
    bool fits(int width, int height) const;
};

struct CaptureChoice {
    uint32_t fourcc = 0;   // 0: nothing usable (why says so)
    bool decoded = false;  // MJPEG / JPEG: every frame decoded on the CPU
    // Empty when a raw format was taken; otherwise why (a compressed format
    // for want of a raw one at this size, or why nothing fits).
    std::string why;
};

// The format to capture WIDTHxHEIGHT in: the asked fourcc when offered, else
// the first of GREY, NV12, NV12M, YUYV offered at that size, else MJPEG or
// JPEG at that size (when this build decodes JPEG), else the first raw format
// offered at all (the camera then says which sizes it takes).
ZT_EXPORT CaptureChoice choose_capture_format(const std::vector<CaptureOffer>& offers, int width,
                                              int height, uint32_t asked = 0);

class ZT_EXPORT CaptureSource {
  public:
    explicit CaptureSource(const CaptureConfig& config);
    ~CaptureSource();
    CaptureSource(const CaptureSource&) = delete;
    CaptureSource& operator=(const CaptureSource&) = delete;

    void start();  // queues every buffer, STREAMON
    void stop();   // STREAMOFF
    // The next captured frame, waiting at most timeout_ms (<0: the config's).
    std::optional<CaptureFrame> dequeue(int timeout_ms = -1);
    // As dequeue(), but when more frames wait, the newest: the older ones go
    // back to the camera without being converted or decoded (added to
    // *skipped when given).
    std::optional<CaptureFrame> dequeue_newest(int timeout_ms = -1, uint64_t* skipped = nullptr);
    // Gives the buffer back to the camera (after the accelerator is done with it).
    void requeue(const CaptureFrame& frame);
    // Queues the frame into the accelerator: the dmabuf when in place, else
    // the luma copy.
    void queue_into(Accelerator& acc, const CaptureFrame& frame, uint64_t cookie) const;

    int poll_fd() const;
    uint32_t fourcc() const;
    int width() const;
    int height() const;
    std::ptrdiff_t luma_stride() const;  // bytes per line of the luma plane
    bool zero_copy() const;              // frames come in place
    int buffers() const;                 // buffers the device allocated
    uint64_t conversions() const;        // frames whose luma was extracted or decoded
    uint64_t corrupt() const;            // frames dropped as undecodable
    const char* corrupt_reason() const;  // why the last of them was ("" if none)
    // Why the format was chosen when it is not a raw one (choose_capture_format).
    const std::string& format_note() const;
    const std::string& description() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace zt
