// zynqtag-bench accel: frames per second and latency of zt::Accelerator,
// synchronous and pipelined, on every backend available here (the CPU always;
// the zynqtag V4L2 device when present). Same 640x480 frames for all.
//
//   zynqtag-bench accel [--json] [--rounds N] [--size WxH] [--in-flight N]
//                       [--batch N] [--device /dev/videoN]
// Sync: each round is one process() call; its time is the frame's latency.
// Pipelined: each round pushes `batch` frames through with in_flight queued;
// fps = batch / time, latency = queue() to dequeue() of each frame.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <zynqtag/accel.hpp>
#include <zynqtag/error.hpp>

#include "bench.hpp"
#include "cli.hpp"

namespace {

using Clock = std::chrono::steady_clock;

zt::Image<uint8_t> make_frame(int w, int h, unsigned seed) {
    zt::Image<uint8_t> img(w, h);
    std::mt19937 rng(seed);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.view().at(x, y) =
                static_cast<uint8_t>((((x / 24) ^ (y / 24)) & 1 ? 190 : 40) + (rng() & 15));
    return img;
}

double median(std::vector<double> v) {
    if (v.empty())
        return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

double p90(std::vector<double> v) {
    if (v.empty())
        return 0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, v.size() * 9 / 10)];
}

struct Result {
    double sync_fps = 0, sync_med = 0, sync_p90 = 0;
    double pipe_fps = 0, pipe_med = 0, pipe_p90 = 0;
};

Result measure(zt::Accelerator& acc, const std::vector<zt::Image<uint8_t>>& frames, int rounds,
               int batch) {
    Result r;
    std::size_t next = 0;
    auto frame = [&] { return frames[next++ % frames.size()].view(); };
    acc.process(frame()).release();  // warm-up
    const std::vector<zt::bench::Candidate> sync = {
        {"sync", [&] { acc.process(frame()).release(); }}};
    const auto t = zt::bench::compare(sync, rounds)[0];
    r.sync_med = t.median_ms;
    r.sync_p90 = t.p90_ms;
    r.sync_fps = t.median_ms > 0 ? 1000.0 / t.median_ms : 0;

    std::vector<Clock::time_point> queued(static_cast<std::size_t>(batch));
    std::vector<double> lat;
    lat.reserve(static_cast<std::size_t>(batch * rounds));
    std::vector<double> per_frame;
    for (int round = 0; round < rounds; ++round) {
        int sent = 0, got = 0;
        const auto t0 = Clock::now();
        while (got < batch) {
            while (sent < batch && acc.free_slots() > 0) {
                queued[static_cast<std::size_t>(sent)] = Clock::now();
                acc.queue(frame(), static_cast<uint64_t>(sent++));
            }
            auto o = acc.dequeue(-1);
            if (!o)
                throw zt::Timeout(acc.description() + ": pipelined frame not done in time");
            lat.push_back(std::chrono::duration<double, std::milli>(
                              Clock::now() - queued[static_cast<std::size_t>(o->cookie())])
                              .count());
            ++got;
        }
        per_frame.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count() /
                            batch);
    }
    const double pf = median(per_frame);
    r.pipe_fps = pf > 0 ? 1000.0 / pf : 0;
    r.pipe_med = median(lat);
    r.pipe_p90 = p90(lat);
    return r;
}

struct AccelOptions {
    std::string size = "640x480";
    int in_flight = 2, batch = 16;
    std::string device;
} g_opt;

void options(CLI::App& app) {
    app.add_option("--size", g_opt.size, "frame size")
        ->type_name("WxH")
        ->check(zt::tools::frame_size());
    app.add_option("--in-flight", g_opt.in_flight, "frames queued at once when pipelined")
        ->type_name("N")
        ->check(zt::tools::range(1, 32, true));
    app.add_option("--batch", g_opt.batch, "frames per pipelined round")
        ->type_name("N")
        ->check(zt::tools::range(1, 100000, true));
    app.add_option("--device", g_opt.device, "the zynqtag video device (default: found by name)")
        ->type_name("PATH");
}

int run(const zt::bench::Args& args) {
    int w = 640, h = 480;
    std::sscanf(g_opt.size.c_str(), "%dx%d", &w, &h);
    const int in_flight = g_opt.in_flight, batch = g_opt.batch;
    const std::string device = g_opt.device;
    const int rounds = args.rounds > 0 ? args.rounds : 40;
    std::vector<zt::Image<uint8_t>> frames;
    for (unsigned s = 0; s < 4; ++s)
        frames.push_back(make_frame(w, h, s));

    zt::bench::Report rep("accel");
    rep.info("frame", std::to_string(w) + "x" + std::to_string(h));
    rep.info("in_flight", in_flight);
    rep.info("rounds", rounds);
    rep.info("batch", batch);
    Result cpu{}, dev{};
    bool have_dev = false;
    for (auto kind : {zt::BackendKind::Cpu, zt::BackendKind::V4l2}) {
        zt::AccelConfig c;
        c.backend = kind;
        c.width = w;
        c.height = h;
        c.in_flight = in_flight;
        c.device = device;
        std::unique_ptr<zt::Accelerator> acc;
        try {
            acc = zt::Accelerator::open(c);
        } catch (const zt::Error& e) {
            rep.info(std::string(zt::to_string(kind)) + " backend",
                     std::string("not available: ") + e.what());
            continue;
        }
        rep.info(std::string(zt::to_string(kind)) + " backend", acc->description());
        const Result r = measure(*acc, frames, rounds, batch);
        const std::string k = zt::to_string(kind);
        rep.row(k + " sync",
                {{"fps", r.sync_fps}, {"lat_med_ms", r.sync_med}, {"lat_p90_ms", r.sync_p90}});
        rep.row(k + " pipelined",
                {{"fps", r.pipe_fps}, {"lat_med_ms", r.pipe_med}, {"lat_p90_ms", r.pipe_p90}});
        if (kind == zt::BackendKind::Cpu) {
            cpu = r;
        } else {
            dev = r;
            have_dev = true;
        }
    }
    if (cpu.sync_fps > 0)
        rep.ratio("cpu pipelined fps / cpu sync fps", cpu.pipe_fps / cpu.sync_fps);
    if (have_dev && dev.sync_fps > 0) {
        rep.ratio("v4l2 pipelined fps / v4l2 sync fps", dev.pipe_fps / dev.sync_fps);
        rep.ratio("v4l2 sync fps / cpu sync fps", dev.sync_fps / cpu.sync_fps);
        rep.ratio("v4l2 pipelined fps / cpu pipelined fps", dev.pipe_fps / cpu.pipe_fps);
    }
    rep.print(args.json);
    return 0;
}

}  // namespace

ZT_BENCH_MODE_OPTIONS("accel", "accelerator API: fps and latency, sync and pipelined, per backend",
                      run, options);
