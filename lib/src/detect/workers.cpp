#include "detect/workers.hpp"

namespace zt {
namespace detail {

WorkerPool::WorkerPool(int threads) {
    for (int i = 1; i < threads; i++)
        workers_.emplace_back([this, i] { loop(i); });
}

WorkerPool::~WorkerPool() {
    {
        std::lock_guard<std::mutex> lock(mu_);
        quit_ = true;
    }
    start_cv_.notify_all();
    for (std::thread& t : workers_)
        t.join();
}

void WorkerPool::take(int worker) {
    for (;;) {
        const int t = next_.fetch_add(1, std::memory_order_relaxed);
        if (t >= tasks_)
            return;
        fn_(ctx_, t, worker);
    }
}

void WorkerPool::loop(int worker) {
    unsigned seen = 0;
    for (;;) {
        {
            std::unique_lock<std::mutex> lock(mu_);
            start_cv_.wait(lock, [&] { return quit_ || generation_ != seen; });
            if (quit_)
                return;
            seen = generation_;
        }
        take(worker);
        {
            std::lock_guard<std::mutex> lock(mu_);
            if (--busy_ == 0)
                done_cv_.notify_one();
        }
    }
}

void WorkerPool::run(int tasks, TaskFn fn, void* ctx) {
    if (workers_.empty() || tasks <= 1) {
        for (int t = 0; t < tasks; t++)
            fn(ctx, t, 0);
        return;
    }
    {
        std::lock_guard<std::mutex> lock(mu_);
        fn_ = fn;
        ctx_ = ctx;
        tasks_ = tasks;
        next_.store(0, std::memory_order_relaxed);
        busy_ = static_cast<int>(workers_.size());
        generation_++;
    }
    start_cv_.notify_all();
    take(0);
    std::unique_lock<std::mutex> lock(mu_);
    done_cv_.wait(lock, [&] { return busy_ == 0; });
}

}  // namespace detail
}  // namespace zt
