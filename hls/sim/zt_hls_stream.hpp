// Project-written stand-in for Xilinx's hls::stream<T> (hls_stream.h), used only
// when the Xilinx headers are absent, so the core's C simulation builds with g++.
//
// Two ways to run a DATAFLOW region (zt_sim::config().threaded):
//  - sequential (the default, as Vitis's csim): the processes run one after
//    the other, so a stream is unbounded and holds a whole frame. Reading an
//    empty stream is a design error (a producer that writes fewer elements
//    than its consumer reads, which hangs the hardware): it throws.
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
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace zt_sim {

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

template <class T>
class stream : public zt_sim::StreamBase {
  public:
    stream() : stream("(unnamed)") {}
    explicit stream(const char* name) : name_(name) {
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
    ~stream() override {
        if (depth_)
            zt_sim::Region::get().remove(this);
    }
    stream(const stream&) = delete;
    stream& operator=(const stream&) = delete;

    void write(const T& v) {
        if (!depth_) {
            q_.push_back(v);
            return;
        }
        zt_sim::Region& r = zt_sim::Region::get();
        std::unique_lock<std::mutex> lk(r.mutex());
        r.block(lk, [this] { return q_.size() < depth_; });
        q_.push_back(v);
        r.wake();
    }
    T read() {
        if (!depth_) {
            if (q_.empty()) {
                throw std::logic_error("hls::stream '" + name_ +
                                       "' read while empty: its producer wrote fewer elements "
                                       "than its consumer reads (a deadlock in hardware)");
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
    void operator<<(const T& v) { write(v); }
    void operator>>(T& v) { v = read(); }
    bool empty() const { return q_.empty(); }
    bool full() const { return depth_ && q_.size() >= depth_; }
    std::size_t size() const { return q_.size(); }
    const std::string& name() const { return name_; }

    std::string state() const override {
        return name_ + "=" + std::to_string(q_.size()) + "/" + std::to_string(depth_);
    }

  private:
    std::deque<T> q_;
    std::string name_;
    std::size_t depth_ = 0;  // 0: sequential mode, unbounded
};

}  // namespace hls
