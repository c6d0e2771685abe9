// Internal V4L2 node wrapper (v4l2_device.hpp).
#include "accel/v4l2_device.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <zynqtag/error.hpp>

namespace zt::detail {

V4l2Node::V4l2Node(const std::string& path) : path_(path) {
    fd_ = UniqueFD(::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC));
    if (!fd_)
        fail("open", errno);
    if (int r = ioctl(VIDIOC_QUERYCAP, &caps_); r < 0)
        fail("VIDIOC_QUERYCAP", -r);
    device_caps_ =
        (caps_.capabilities & V4L2_CAP_DEVICE_CAPS) ? caps_.device_caps : caps_.capabilities;
}

int V4l2Node::ioctl(unsigned long request, void* arg) const noexcept {
    int r;
    do {
        r = ::ioctl(fd_.get(), request, arg);
    } while (r < 0 && errno == EINTR);
    return r < 0 ? -errno : 0;
}

void V4l2Node::xioctl(unsigned long request, void* arg, const char* name) const {
    if (int r = ioctl(request, arg); r < 0)
        fail(name, -r);
}

void V4l2Node::fail(const std::string& op, int err) const {
    throw DeviceError(path_, op, err);
}

std::string V4l2Node::driver() const {
    return std::string(reinterpret_cast<const char*>(caps_.driver),
                       strnlen(reinterpret_cast<const char*>(caps_.driver), sizeof caps_.driver));
}

std::string V4l2Node::bus_info() const {
    return std::string(
        reinterpret_cast<const char*>(caps_.bus_info),
        strnlen(reinterpret_cast<const char*>(caps_.bus_info), sizeof caps_.bus_info));
}

short V4l2Node::wait(short events, int timeout_ms) const {
    pollfd p{fd_.get(), events, 0};
    int r;
    do {
        r = ::poll(&p, 1, timeout_ms);
    } while (r < 0 && errno == EINTR);
    if (r < 0)
        fail("poll", errno);
    return r == 0 ? 0 : p.revents;
}

std::vector<std::string> video_node_names() {
    std::vector<std::pair<int, std::string>> nodes;
    if (DIR* d = ::opendir("/dev")) {
        while (dirent* e = ::readdir(d)) {
            int n;
            char tail;
            if (std::sscanf(e->d_name, "video%d%c", &n, &tail) == 1)
                nodes.emplace_back(n, e->d_name);
        }
        ::closedir(d);
    }
    std::sort(nodes.begin(), nodes.end());
    std::vector<std::string> names;
    for (auto& node : nodes)
        names.push_back(std::move(node.second));
    return names;
}

std::string fourcc_str(uint32_t f) {
    std::string s(4, ' ');
    for (int i = 0; i < 4; ++i)
        s[static_cast<std::size_t>(i)] = static_cast<char>((f >> (8 * i)) & 0x7f);
    return s;
}

}  // namespace zt::detail
