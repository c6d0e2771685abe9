// Project-written stand-in for Xilinx's hls::stream<T> (hls_stream.h), used only
// when the Xilinx headers are absent, so the core's C simulation builds with g++.
//
// Its public members are those of Xilinx's C simulation model (include/
// hls_stream.h of Xilinx/HLS_arbitrary_Precision_Types, Apache-2.0), with the
// same signatures and constness: stream() and stream(const std::string);
// copying private (here deleted); a virtual destructor; bool empty() and
// size_t size() non-const; bool full() const; T read() and void read(T&);
// void write(const T&); bool read_nb(T&); bool write_nb(const T&); void
// operator>>(T&) and void operator<<(const T&). Nothing else is public, so
// code that builds here builds against Xilinx's header
// (tests/hls/hls_decls_probe.cpp records and compares the declarations).
//
// Two ways to run a DATAFLOW region (zt_sim::config().threaded):
//  - sequential (the default, as Vitis's csim): the processes run one after
//    the other, so a stream is unbounded and holds a whole frame. A read of an
//    empty stream does what Xilinx's model does: it prints a warning on
//    std::cout and returns T(). It is a design error (a producer that writes
//    fewer elements than its consumer reads, which hangs the hardware), so the
//    stand-in also counts it (zt_sim::empty_reads()), and the testbench fails
//    the case. A stream destroyed with data left warns as Xilinx's does.
//  - threaded: each process (ZT_PROCESS in hls/zt_core.cpp) runs in its own
//    thread and every stream is bounded to the depth its STREAM pragma gives
//    (zt_sim::config().depths, by stream name), blocking as a hardware FIFO
//    does. When every live process is blocked the region has deadlocked: the
//    stand-in reports which streams were full and which empty, and throws.
//    Hardware FIFOs plus pipeline registers hold at least as much as these
//    bounded streams, so a region that completes here cannot deadlock in
//    hardware for lack of FIFO depth.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace zt_sim {

// Reads of an empty stream in sequential mode since the last reset.
inline std::size_t& empty_read_count() {
    static std::size_t n = 0;
    return n;
}
inline std::size_t empty_reads() {
    return empty_read_count();
}
inline void reset_empty_reads() {
    empty_read_count() = 0;
}

struct Config {
    bool threaded = false;
    std::map<std::string, std::size_t> depths;  // stream name -> FIFO depth
    std::size_t forced_depth = 0;               // nonzero: every stream this deep
};

inline Config& config() {
    static Config c;
    return c;
}

class StreamBase;

// Shared state of one threaded DATAFLOW region: one lock for every stream,
// the count of live and blocked processes, the first failure.
class Region {
  public:
    static Region& get() {
        static Region r;
        return r;
    }
    std::mutex& mutex() { return m_; }

    // Called with the lock held by a process that must wait until ready();
    // throws if the region is, or with this wait becomes, deadlocked: every
    // live process waiting and none of their conditions true (evaluated under
    // the lock, so a process that was woken but has not run yet still counts
    // as able to go on).
    void block(std::unique_lock<std::mutex>& lk, const std::function<bool()>& ready) {
        if (ready())
            return;
        waiters_.push_back(&ready);
        while (!ready()) {
            if (!failed_ && !starting_ && all_stuck_locked())
                fail_locked(deadlock_report());
            if (failed_) {
                drop_waiter(&ready);
                throw std::runtime_error("DATAFLOW region aborted");
            }
            cv_.wait(lk);
        }
        drop_waiter(&ready);
    }
    void wake() { cv_.notify_all(); }

    // Starts one process. Deadlock detection waits until join(): while the
    // region is still starting its processes, a blocked first process is only
    // waiting for the next one to exist.
    void spawn(std::function<void()> body) {
        {
            std::lock_guard<std::mutex> lk(m_);
            ++running_;
            starting_ = true;
        }
        threads_.emplace_back([this, body = std::move(body)] {
            try {
                body();
            } catch (...) {
                std::lock_guard<std::mutex> lk(m_);
                if (!failed_) {
                    failed_ = true;
                    error_ = std::current_exception();
                }
            }
            std::lock_guard<std::mutex> lk(m_);
            --running_;
            if (running_ > 0 && !failed_ && !starting_ && all_stuck_locked())
                fail_locked(deadlock_report());
            cv_.notify_all();
        });
    }
    // Joins every process; rethrows the first failure.
    void join() {
        {
            std::lock_guard<std::mutex> lk(m_);
            starting_ = false;
            if (running_ > 0 && !failed_ && all_stuck_locked())
                fail_locked(deadlock_report());
            cv_.notify_all();
        }
        for (auto& t : threads_)
            t.join();
        threads_.clear();
        std::exception_ptr e = error_;
        error_ = nullptr;
        failed_ = false;
        running_ = 0;
        waiters_.clear();
        if (e)
            std::rethrow_exception(e);
    }

    void add(StreamBase* s) {
        std::lock_guard<std::mutex> lk(m_);
        streams_.insert(s);
    }
    void remove(StreamBase* s) {
        std::lock_guard<std::mutex> lk(m_);
        streams_.erase(s);
    }

  private:
    bool all_stuck_locked() const {
        if (static_cast<int>(waiters_.size()) < running_)
            return false;
        for (const auto* w : waiters_) {
            if ((*w)())
                return false;
        }
        return true;
    }
    void drop_waiter(const std::function<bool()>* w) {
        for (auto it = waiters_.begin(); it != waiters_.end(); ++it) {
            if (*it == w) {
                waiters_.erase(it);
                return;
            }
        }
    }
    void fail_locked(const std::string& what) {
        failed_ = true;
        error_ = std::make_exception_ptr(std::runtime_error(what));
        cv_.notify_all();
    }
    std::string deadlock_report() const;

    std::mutex m_;
    std::condition_variable cv_;
    std::vector<std::thread> threads_;
    std::set<StreamBase*> streams_;
    std::vector<const std::function<bool()>*> waiters_;
    int running_ = 0;
    bool starting_ = false;
    bool failed_ = false;
    std::exception_ptr error_;
};

class StreamBase {
  public:
    virtual ~StreamBase() = default;

  private:
    friend class Region;
    virtual std::string state() const = 0;  // called with the region's lock held
};

inline std::string Region::deadlock_report() const {
    std::string s = "DATAFLOW deadlock: every live process is blocked; streams:";
    for (const StreamBase* st : streams_)
        s += " " + st->state();
    return s;
}

// One DATAFLOW process: its own thread in threaded mode, a plain call otherwise.
inline void process(const std::function<void()>& body) {
    if (config().threaded)
        Region::get().spawn(body);
    else
        body();
}
inline void join() {
    if (config().threaded)
        Region::get().join();
}

}  // namespace zt_sim

namespace hls {

template <typename T>
class stream : private zt_sim::StreamBase {
  public:
    stream() : stream(std::string("hls_stream")) {}
    stream(const std::string name) : name_(name) {  // NOLINT: as Xilinx declares it
        const zt_sim::Config& c = zt_sim::config();
        if (c.threaded) {
            auto it = c.depths.find(name_);
            if (c.forced_depth == 0 && it == c.depths.end())
                throw std::logic_error("hls::stream '" + name_ +
                                       "' has no depth (no STREAM pragma names it)");
            depth_ = c.forced_depth ? c.forced_depth : it->second;
            zt_sim::Region::get().add(this);
        }
    }
    stream(const stream&) = delete;
    stream& operator=(const stream&) = delete;

    void operator>>(T& rdata) { read(rdata); }
    void operator<<(const T& wdata) { write(wdata); }

    ~stream() override {
        if (depth_)
            zt_sim::Region::get().remove(this);
        if (!q_.empty())
            std::cout << "WARNING: hls::stream '" << name_ << "' destroyed with " << q_.size()
                      << " element(s) left (the RTL would hang or see stale data)" << std::endl;
    }

    bool empty() { return q_.empty(); }
    bool full() const { return depth_ && q_.size() >= depth_; }

    void read(T& head) { head = read(); }
    T read() {
        if (!depth_) {
            if (q_.empty()) {
                ++zt_sim::empty_read_count();
                std::cout << "WARNING: hls::stream '" << name_
                          << "' read while empty: its producer wrote fewer elements than its "
                             "consumer reads (the RTL would hang)"
                          << std::endl;
                return T();
            }
            T v = q_.front();
            q_.pop_front();
            return v;
        }
        zt_sim::Region& r = zt_sim::Region::get();
        std::unique_lock<std::mutex> lk(r.mutex());
        r.block(lk, [this] { return !q_.empty(); });
        T v = q_.front();
        q_.pop_front();
        r.wake();
        return v;
    }

    void write(const T& tail) {
        if (!depth_) {
            q_.push_back(tail);
            return;
        }
        zt_sim::Region& r = zt_sim::Region::get();
        std::unique_lock<std::mutex> lk(r.mutex());
        r.block(lk, [this] { return q_.size() < depth_; });
        q_.push_back(tail);
        r.wake();
    }

    // Non-blocking: as Xilinx's, read_nb of an empty stream sets T() and
    // returns false; write_nb into a full (threaded-mode) FIFO returns false.
    bool read_nb(T& head) {
        std::unique_lock<std::mutex> lk;
        if (depth_)
            lk = std::unique_lock<std::mutex>(zt_sim::Region::get().mutex());
        if (q_.empty()) {
            head = T();
            return false;
        }
        head = q_.front();
        q_.pop_front();
        if (depth_)
            zt_sim::Region::get().wake();
        return true;
    }
    bool write_nb(const T& tail) {
        std::unique_lock<std::mutex> lk;
        if (depth_)
            lk = std::unique_lock<std::mutex>(zt_sim::Region::get().mutex());
        if (depth_ && q_.size() >= depth_)
            return false;
        q_.push_back(tail);
        if (depth_)
            zt_sim::Region::get().wake();
        return true;
    }

    std::size_t size() { return q_.size(); }

  private:
    std::string state() const override {
        return name_ + "=" + std::to_string(q_.size()) + "/" + std::to_string(depth_);
    }

    std::deque<T> q_;
    std::string name_;
    std::size_t depth_ = 0;  // 0: sequential mode, unbounded
};

}  // namespace hls
