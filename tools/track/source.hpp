// Frame sources of zynqtag-track: a V4L2 capture device (zt::CaptureSource:
// the buffers' own timestamps, GREY / NV12 by dmabuf into the accelerator,
// YUYV's luma copied, MJPEG decoded to gray), or files: an image, a printf-style image sequence
// ("frames/%04d.pgm") or a video. PGM images are read by zynqtag itself; other
// images and videos through OpenCV where the build has it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <zynqtag/accel.hpp>
#include <zynqtag/camera_source.hpp>
#include <zynqtag/image.hpp>

namespace zt::track {

int64_t monotonic_us();

struct Frame {
    GrayView gray;            // valid until release()
    uint64_t capture_us = 0;  // CLOCK_MONOTONIC, microseconds
    int64_t index = 0;        // frame number of the source
    int slot = -1;            // the source's buffer
    CaptureFrame cam;         // camera frames
};

enum class Next { Frame, Timeout, End, Lost };

struct SourceConfig {
    std::string source;
    int width = 640, height = 480;  // camera
    uint32_t fourcc = 0;            // camera, 0: zt::choose_capture_format
    int buffers = 4;
    int timeout_ms = 2000;
};

class Source {
  public:
    virtual ~Source() = default;
    // The next frame, waiting at most timeout_ms. Lost: the device failed
    // (here or in an earlier release()); frames handed out before must not
    // be released, but their memory stays mapped until the following call,
    // so the caller drains whatever still reads them (the accelerator) first.
    // The source reopens itself on later calls (Timeout until it does).
    virtual Next next(Frame& f, int timeout_ms) = 0;
    // Another frame can be had without waiting.
    virtual bool ready() = 0;
    virtual void queue_into(Accelerator& acc, const Frame& f, uint64_t cookie) = 0;
    virtual void release(const Frame& f) = 0;
    virtual bool live() const = 0;  // a camera (frames may be dropped) or a file (never)
    virtual int width() const = 0;
    virtual int height() const = 0;
    // The accelerator's in_stride for this source's frames (0: any).
    virtual std::ptrdiff_t accel_stride() const = 0;
    virtual std::string description() const = 0;
    uint64_t frames_in = 0;  // frames delivered by the device or file
    uint64_t dropped = 0;    // frames the device skipped (sequence gaps) or we skipped for newer
    uint64_t errors = 0;     // device failures (each followed by a reopen)
    uint64_t corrupt = 0;    // camera frames that could not be decoded (also in dropped)
};

// Opens SRC: a character device -> camera, otherwise a file. Throws zt::Error
// when a file cannot be opened; a camera that is absent is retried.
std::unique_ptr<Source> open_source(const SourceConfig& cfg);

// "GREY", "YUYV", "NV12", "NV12M", "MJPEG" (or "MJPG"), "JPEG", "auto" -> fourcc
// (0 for auto). Throws InvalidArgument.
uint32_t fourcc_from_string(const std::string& s);

}  // namespace zt::track
