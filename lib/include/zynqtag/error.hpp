// libzynqtag reports every failure by exception, one hierarchy for the whole
// library. Each message names what failed: the device or file, the operation
// (ioctl, syscall) and strerror(errno) when there is one.
#pragma once

#include <stdexcept>
#include <string>

#include <zynqtag/export.h>

namespace zt {

class ZT_EXPORT Error : public std::runtime_error {
  public:
    explicit Error(const std::string& what, int err = 0) : std::runtime_error(what), errno_(err) {}
    int error_code() const noexcept { return errno_; }  // errno, or 0

  private:
    int errno_;
};

// The caller passed something the library or device cannot take.
class ZT_EXPORT InvalidArgument : public Error {
  public:
    using Error::Error;
};

// A system call or ioctl on a device failed.
class ZT_EXPORT DeviceError : public Error {
  public:
    // "/dev/video0: VIDIOC_QBUF: Invalid argument"
    DeviceError(const std::string& device, const std::string& op, int err);
};

// A file could not be read or written.
class ZT_EXPORT IoError : public Error {
  public:
    using Error::Error;
};

// A wait ran out of time (pipelined dequeue, device completion).
class ZT_EXPORT Timeout : public Error {
  public:
    using Error::Error;
};

}  // namespace zt
