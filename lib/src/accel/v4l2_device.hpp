// Internal: a thin V4L2 node wrapper after libcamera's V4L2VideoDevice. The
// ioctl wrapper returns 0 or -errno and never logs or throws; callers raise
// one DeviceError naming the node, the ioctl and errno (fail()).
#pragma once

#include <linux/videodev2.h>

#include <string>
#include <vector>

#include <zynqtag/unique_fd.hpp>

namespace zt::detail {

class V4l2Node {
  public:
    V4l2Node() = default;
    // Opens non-blocking and queries the capabilities once.
    explicit V4l2Node(const std::string& path);

    int ioctl(unsigned long request, void* arg) const noexcept;
    // ioctl that throws DeviceError(path, name, errno) on failure.
    void xioctl(unsigned long request, void* arg, const char* name) const;
    [[noreturn]] void fail(const std::string& op, int err) const;

    int fd() const { return fd_.get(); }
    const std::string& path() const { return path_; }
    const v4l2_capability& caps() const { return caps_; }
    uint32_t device_caps() const { return device_caps_; }
    std::string driver() const;
    std::string bus_info() const;
    bool is_m2m_mplane() const { return device_caps_ & V4L2_CAP_VIDEO_M2M_MPLANE; }
    bool is_capture() const {
        return device_caps_ & (V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_VIDEO_CAPTURE_MPLANE);
    }
    bool is_capture_mplane() const { return device_caps_ & V4L2_CAP_VIDEO_CAPTURE_MPLANE; }
    bool has_streaming() const { return device_caps_ & V4L2_CAP_STREAMING; }

    // Waits for `events` (poll) at most timeout_ms; returns revents, 0 on
    // timeout, throws on poll failure.
    short wait(short events, int timeout_ms) const;

  private:
    UniqueFD fd_;
    std::string path_;
    v4l2_capability caps_{};
    uint32_t device_caps_ = 0;
};

// "GREY", "YUYV" for a fourcc.
std::string fourcc_str(uint32_t fourcc);

// The /dev/videoN node names ("video0", ...), in order of N.
std::vector<std::string> video_node_names();

}  // namespace zt::detail
