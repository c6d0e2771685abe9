// Where MAVLink frames go: a UDP peer ("udp:HOST:PORT") or a serial port
// ("serial:DEVICE:BAUD"). Sending never blocks longer than a few
// milliseconds and never throws: an error is counted, reported (at most once
// a second per link) and, for a serial port, the port is reopened later
// (a USB adapter unplugged and plugged back in).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <netinet/in.h>

namespace zt::track {

struct LinkStats {
    uint64_t frames = 0;  // frames written completely
    uint64_t bytes = 0;
    uint64_t errors = 0;  // frames lost to an error (send failed, port gone, would block)
    uint64_t reopens = 0;
};

class Link {
  public:
    // Parses and opens the spec. Throws InvalidArgument for a bad spec and
    // IoError when the destination cannot be set up at all (a host name that
    // does not resolve). A serial port that is absent at start is retried.
    explicit Link(const std::string& spec);
    ~Link();
    Link(const Link&) = delete;
    Link& operator=(const Link&) = delete;

    // Sends one frame; false when it was lost (counted and reported).
    bool send(const uint8_t* data, std::size_t len);
    const std::string& spec() const { return spec_; }
    const LinkStats& stats() const { return stats_; }
    // The last error message ("" when none).
    const std::string& last_error() const { return last_error_; }

  private:
    void open_serial();
    void fail(const char* what, int err);
    std::string spec_;
    bool udp_ = false;
    int fd_ = -1;
    sockaddr_storage addr_{};
    socklen_t addr_len_ = 0;
    std::string device_;
    int baud_ = 0;
    int64_t next_reopen_ms_ = 0;
    int64_t last_report_ms_ = -1000000;
    LinkStats stats_;
    std::string last_error_;
};

// "udp:127.0.0.1:14550" / "serial:/dev/ttyUSB0:921600" syntax check without
// opening (for the configuration's validation). Throws InvalidArgument.
void check_link_spec(const std::string& spec);

}  // namespace zt::track
