// RAII file descriptors (zynqtag/unique_fd.hpp).
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <string>

#include <zynqtag/error.hpp>
#include <zynqtag/unique_fd.hpp>

namespace zt {

void UniqueFD::reset(int fd) noexcept {
    if (fd_ >= 0 && fd_ != fd)
        ::close(fd_);
    fd_ = fd;
}

SharedFD::SharedFD(UniqueFD fd) {
    if (fd.is_valid())
        fd_ = std::make_shared<UniqueFD>(std::move(fd));
}

UniqueFD SharedFD::dup() const {
    if (!is_valid())
        throw InvalidArgument("SharedFD::dup: no file descriptor");
    const int fd = ::fcntl(get(), F_DUPFD_CLOEXEC, 0);
    if (fd < 0)
        throw DeviceError("fd " + std::to_string(get()), "fcntl(F_DUPFD_CLOEXEC)", errno);
    return UniqueFD(fd);
}

}  // namespace zt
