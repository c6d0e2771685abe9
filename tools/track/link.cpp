#include "link.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include <zynqtag/error.hpp>

namespace zt::track {
namespace {

int64_t now_ms() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1000000;
}

struct Baud {
    int rate;
    speed_t code;
};
const Baud kBauds[] = {{9600, B9600},       {19200, B19200},     {38400, B38400},
                       {57600, B57600},     {115200, B115200},   {230400, B230400},
                       {460800, B460800},   {500000, B500000},   {921600, B921600},
                       {1000000, B1000000}, {1500000, B1500000}, {2000000, B2000000},
                       {3000000, B3000000}};

speed_t baud_code(int rate) {
    for (const Baud& b : kBauds)
        if (b.rate == rate)
            return b.code;
    return 0;
}

struct Parsed {
    bool udp = false;
    std::string host_or_device;
    long number = 0;  // port or baud
};

Parsed parse(const std::string& spec) {
    Parsed p;
    const auto bad = [&](const std::string& why) {
        return InvalidArgument("--mavlink '" + spec + "': " + why +
                               " (expected udp:HOST:PORT or serial:DEVICE:BAUD)");
    };
    std::string rest;
    if (spec.rfind("udp:", 0) == 0) {
        p.udp = true;
        rest = spec.substr(4);
    } else if (spec.rfind("serial:", 0) == 0) {
        rest = spec.substr(7);
    } else {
        throw bad("unknown kind");
    }
    const std::size_t c = rest.rfind(':');
    if (c == std::string::npos || c == 0 || c + 1 == rest.size())
        throw bad(p.udp ? "needs a host and a port" : "needs a device and a baud rate");
    p.host_or_device = rest.substr(0, c);
    const std::string num = rest.substr(c + 1);
    char* end = nullptr;
    p.number = std::strtol(num.c_str(), &end, 10);
    if (*end != '\0')
        throw bad("'" + num + "' is not a number");
    if (p.udp && (p.number < 1 || p.number > 65535))
        throw bad("port " + num + " out of 1..65535");
    if (!p.udp && baud_code(static_cast<int>(p.number)) == 0) {
        std::string list;
        for (const Baud& b : kBauds)
            list += (list.empty() ? "" : ", ") + std::to_string(b.rate);
        throw bad("baud rate " + num + " not one of " + list);
    }
    return p;
}

}  // namespace

void check_link_spec(const std::string& spec) {
    parse(spec);
}

Link::Link(const std::string& spec) : spec_(spec) {
    const Parsed p = parse(spec);
    udp_ = p.udp;
    if (udp_) {
        addrinfo hints{};
        hints.ai_family = AF_UNSPEC;
        hints.ai_socktype = SOCK_DGRAM;
        addrinfo* res = nullptr;
        const std::string port = std::to_string(p.number);
        const int r = getaddrinfo(p.host_or_device.c_str(), port.c_str(), &hints, &res);
        if (r != 0 || !res)
            throw IoError(spec + ": cannot resolve '" + p.host_or_device + "': " + gai_strerror(r));
        std::memcpy(&addr_, res->ai_addr, res->ai_addrlen);
        addr_len_ = res->ai_addrlen;
        fd_ = ::socket(res->ai_family, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
        const int err = errno;
        freeaddrinfo(res);
        if (fd_ < 0)
            throw IoError(spec + ": socket: " + std::strerror(err), err);
    } else {
        device_ = p.host_or_device;
        baud_ = static_cast<int>(p.number);
        open_serial();
    }
}

Link::~Link() {
    if (fd_ >= 0)
        ::close(fd_);
}

void Link::fail(const char* what, int err) {
    stats_.errors++;
    const int64_t t = now_ms();
    if (t - last_report_ms_ >= 1000) {
        last_report_ms_ = t;
        // built in place: no allocation once the string has grown to a message's length
        last_error_.assign(spec_).append(": ").append(what).append(": ").append(std::strerror(err));
        std::fprintf(stderr, "zynqtag-track: %s (%llu frame(s) lost so far)\n", last_error_.c_str(),
                     static_cast<unsigned long long>(stats_.errors));
    }
}

void Link::open_serial() {
    next_reopen_ms_ = now_ms() + 1000;
    const int fd = ::open(device_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        fail("open", errno);
        return;
    }
    termios t{};
    if (tcgetattr(fd, &t) == 0) {
        cfmakeraw(&t);
        t.c_cflag |= CLOCAL | CREAD;
        t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS);
        cfsetispeed(&t, baud_code(baud_));
        cfsetospeed(&t, baud_code(baud_));
        if (tcsetattr(fd, TCSANOW, &t) != 0) {
            fail("tcsetattr", errno);
            ::close(fd);
            return;
        }
    } else if (errno != ENOTTY) {
        // a plain file or pipe works too (tests, logging); anything else is an error
        fail("tcgetattr", errno);
        ::close(fd);
        return;
    }
    if (stats_.frames || stats_.errors)
        stats_.reopens++;
    fd_ = fd;
}

bool Link::send(const uint8_t* data, std::size_t len) {
    if (fd_ < 0) {
        if (udp_ || now_ms() < next_reopen_ms_) {
            stats_.errors++;
            return false;
        }
        open_serial();
        if (fd_ < 0)
            return false;
    }
    if (udp_) {
        const ssize_t r = ::sendto(fd_, data, len, MSG_DONTWAIT | MSG_NOSIGNAL,
                                   reinterpret_cast<const sockaddr*>(&addr_), addr_len_);
        if (r != static_cast<ssize_t>(len)) {
            fail("sendto", r < 0 ? errno : EMSGSIZE);
            return false;
        }
    } else {
        // a frame goes whole or not at all; at most 20 ms waiting for room
        std::size_t done = 0;
        int waited = 0;
        while (done < len) {
            const ssize_t r = ::write(fd_, data + done, len - done);
            if (r > 0) {
                done += static_cast<std::size_t>(r);
                continue;
            }
            const int err = r < 0 ? errno : EIO;
            if (err == EINTR)
                continue;
            if (err == EAGAIN && waited < 20) {
                pollfd p{fd_, POLLOUT, 0};
                ::poll(&p, 1, 5);
                waited += 5;
                continue;
            }
            fail("write", err);
            if (err != EAGAIN) {  // the port is gone: reopen it later
                ::close(fd_);
                fd_ = -1;
                next_reopen_ms_ = now_ms() + 1000;
            }
            return false;
        }
    }
    stats_.frames++;
    stats_.bytes += len;
    return true;
}

}  // namespace zt::track
