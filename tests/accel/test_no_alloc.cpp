// Steady-state frame processing makes no heap allocation: global operator new
// is counted around sync and pipelined loops on the CPU backend (after one
// warm-up frame, which sizes the worker's scratch lines).
#include <poll.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>

#include <zynqtag/accel.hpp>

#include "../common/count_new.hpp"

int main() {
    zt::AccelConfig c;
    c.backend = zt::BackendKind::Cpu;
    c.in_flight = 2;
    // Counts allocations, not time: a frame may take seconds on a loaded
    // machine under a sanitizer (the default 2 s wait is not the point here).
    c.timeout_ms = 60000;
    auto acc = zt::Accelerator::open(c);
    zt::Image<uint8_t> frame(640, 480);
    for (int y = 0; y < 480; ++y)
        for (int x = 0; x < 640; ++x)
            frame.view().at(x, y) = static_cast<uint8_t>(x ^ y);
    zt::PlaneSet out;
    out.resize(640, 480);

    // Warm-up: first frame on each thread sizes the scratch lines.
    acc->process(frame.view(), out.out());
    acc->queue(frame.view(), 0);
    acc->dequeue(-1);

    const long before_sync = g_news.load();
    for (int i = 0; i < 20; ++i)
        acc->process(frame.view(), out.out());
    for (int i = 0; i < 20; ++i) {
        zt::Output o = acc->process(frame.view());
        o.copy_to(out.out());
    }
    const long sync_allocs = g_news.load() - before_sync;

    const long before_pipe = g_news.load();
    int sent = 0, got = 0;
    bool ok = true;
    while (got < 50) {
        while (sent < 50 && acc->free_slots() > 0)
            acc->queue(frame.view(), static_cast<uint64_t>(sent++));
        pollfd p{acc->poll_fd(), POLLIN, 0};
        if (::poll(&p, 1, 5000) != 1) {
            ok = false;
            break;
        }
        while (auto o = acc->dequeue(0))
            ++got;
    }
    const long pipe_allocs = g_news.load() - before_pipe;
    std::printf("heap allocations: sync 40 frames: %ld, pipelined 50 frames: %ld\n", sync_allocs,
                pipe_allocs);
    if (!ok) {
        std::printf("FAIL: pipelined frame did not complete within 5 s\n");
        return 1;
    }
    if (sync_allocs != 0 || pipe_allocs != 0) {
        std::printf("FAIL: steady-state frames allocated\n");
        return 1;
    }
    std::printf("PASS\n");
    return 0;
}
