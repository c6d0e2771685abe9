// Project-written stand-in for Xilinx's hls::stream<T> (hls_stream.h), used only
// when the Xilinx headers are absent, so the core's C simulation builds with g++.
//
// C simulation runs the DATAFLOW processes one after the other, so a stream must
// hold a whole frame: it is unbounded here (the depth pragmas matter only in
// hardware). Reading an empty stream is a design error, a producer that writes
// fewer elements than its consumer reads, which deadlocks the hardware: the
// stand-in throws instead of returning garbage.
#pragma once

#include <cstddef>
#include <deque>
#include <stdexcept>
#include <string>

namespace hls {

template <class T>
class stream {
  public:
    stream() : name_("(unnamed)") {}
    explicit stream(const char* name) : name_(name) {}
    stream(const stream&) = delete;
    stream& operator=(const stream&) = delete;

    void write(const T& v) { q_.push_back(v); }
    T read() {
        if (q_.empty()) {
            throw std::logic_error("hls::stream '" + name_ +
                                   "' read while empty: its producer wrote fewer elements than "
                                   "its consumer reads (a deadlock in hardware)");
        }
        T v = q_.front();
        q_.pop_front();
        return v;
    }
    void operator<<(const T& v) { write(v); }
    void operator>>(T& v) { v = read(); }
    bool empty() const { return q_.empty(); }
    bool full() const { return false; }
    std::size_t size() const { return q_.size(); }
    const std::string& name() const { return name_; }

  private:
    std::deque<T> q_;
    std::string name_;
};

}  // namespace hls
