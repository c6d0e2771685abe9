// A fixed pool of worker threads for the detector's per-pixel stages, in the
// manner of apriltag 3's workerpool: a stage is split into numbered tasks
// (about ten per thread) that the workers and the calling thread take in turn.
// Running a stage allocates nothing; the threads live as long as the pool.
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace zt {
namespace detail {

class WorkerPool {
  public:
    using TaskFn = void (*)(void* ctx, int task, int worker);

    explicit WorkerPool(int threads);
    ~WorkerPool();
    WorkerPool(const WorkerPool&) = delete;
    WorkerPool& operator=(const WorkerPool&) = delete;

    // Threads taking part, the caller included (>= 1). Worker ids passed to
    // fn are 0..threads()-1 (0 is the caller), for per-thread scratch.
    int threads() const { return static_cast<int>(workers_.size()) + 1; }

    // Runs fn(ctx, t, worker) for every t in [0, tasks) and returns when all
    // have finished. Not reentrant.
    void run(int tasks, TaskFn fn, void* ctx);

  private:
    void loop(int worker);
    void take(int worker);

    std::vector<std::thread> workers_;
    std::mutex mu_;
    std::condition_variable start_cv_;  // workers wait for a new generation
    std::condition_variable done_cv_;   // the caller waits for busy_ == 0
    // protected by mu_:
    unsigned generation_ = 0;
    bool quit_ = false;
    int busy_ = 0;
    TaskFn fn_ = nullptr;
    void* ctx_ = nullptr;
    int tasks_ = 0;
    // lock-free:
    std::atomic<int> next_{0};
};

}  // namespace detail
}  // namespace zt
