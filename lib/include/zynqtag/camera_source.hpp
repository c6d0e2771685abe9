// A V4L2 capture device as the frame source of an Accelerator, by DMABUF.
//
// The camera allocates its buffers (MMAP) and exports them (VIDIOC_EXPBUF).
// When the luma plane already is a GREY image (GREY; NV12 / NV12M, whose Y
// plane comes first) the exported dmabuf goes to the accelerator as it is;
// YUYV interleaves luma with chroma, so its luma is extracted into a copy
// (counted in conversions()). Single- and multi-planar capture both work.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <zynqtag/accel.hpp>
#include <zynqtag/image.hpp>

namespace zt {

struct CaptureConfig {
    std::string device;  // "/dev/videoN"; empty: the first video capture node
    int width = 640;
    int height = 480;
    // V4L2 fourcc to ask for; 0: the first of GREY, NV12, NV12M, YUYV the
    // device offers.
    uint32_t fourcc = 0;
    int buffers = 4;
    int timeout_ms = 2000;
};

struct CaptureFrame {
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

class CaptureSource {
  public:
    explicit CaptureSource(const CaptureConfig& config);
    ~CaptureSource();
    CaptureSource(const CaptureSource&) = delete;
    CaptureSource& operator=(const CaptureSource&) = delete;

    void start();  // queues every buffer, STREAMON
    void stop();   // STREAMOFF
    // The next captured frame, waiting at most timeout_ms (<0: the config's).
    std::optional<CaptureFrame> dequeue(int timeout_ms = -1);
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
    uint64_t conversions() const;        // frames whose luma was extracted
    const std::string& description() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace zt
