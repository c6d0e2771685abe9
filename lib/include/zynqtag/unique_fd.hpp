// File descriptors as RAII types, after libcamera's base/unique_fd.h and
// shared_fd.h: UniqueFD owns one descriptor and is move-only; SharedFD shares
// one among owners (a buffer plane, an imported dmabuf) and dup() gives a
// UniqueFD of its own.
#pragma once

#include <memory>

#include <zynqtag/export.h>

namespace zt {

class ZT_EXPORT UniqueFD {
  public:
    UniqueFD() = default;
    explicit UniqueFD(int fd) noexcept : fd_(fd) {}
    UniqueFD(UniqueFD&& o) noexcept : fd_(o.release()) {}
    UniqueFD& operator=(UniqueFD&& o) noexcept {
        reset(o.release());
        return *this;
    }
    UniqueFD(const UniqueFD&) = delete;
    UniqueFD& operator=(const UniqueFD&) = delete;
    ~UniqueFD() { reset(); }

    int get() const noexcept { return fd_; }
    bool is_valid() const noexcept { return fd_ >= 0; }
    explicit operator bool() const noexcept { return is_valid(); }
    // Gives up ownership; the caller must close the descriptor.
    [[nodiscard]] int release() noexcept {
        const int fd = fd_;
        fd_ = -1;
        return fd;
    }
    void reset(int fd = -1) noexcept;

  private:
    int fd_ = -1;
};

class ZT_EXPORT SharedFD {
  public:
    SharedFD() = default;
    explicit SharedFD(UniqueFD fd);
    int get() const noexcept { return fd_ ? fd_->get() : -1; }
    bool is_valid() const noexcept { return get() >= 0; }
    explicit operator bool() const noexcept { return is_valid(); }
    // A new descriptor of the same open file; throws zt::Error on failure.
    UniqueFD dup() const;

  private:
    std::shared_ptr<UniqueFD> fd_;
};

}  // namespace zt
