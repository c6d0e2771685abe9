// libFuzzer target: the C API's argument checks (lib/include/zynqtag/zynqtag.h)
// on the CPU backend. The input is a configuration (sizes, strides, sigma,
// plane mask, in-flight count, backend value, struct_size; valid and invalid)
// and then a sequence of calls: process, queue, queue_dmabuf, dequeue,
// release, output planes and fds, stats, and calls with NULL arguments.
// The contract checked, beyond "no crash, no sanitizer report":
//  - every status is one of zt_status, and an error leaves a message;
//  - a call given a stride smaller than its line (or, for 16-bit planes, not
//    a whole number of pixels) never returns ZT_OK;
//  - a NULL where a pointer is needed gives ZT_ERR_INVALID;
//  - planes of a dequeued output are readable over width x height.
// Buffers are sized exactly to what the arguments claim, so the library
// reading or writing past them is an ASan report.
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <zynqtag/pixel.h>
#include <zynqtag/zynqtag.h>
#include <zynqtag/cpu_planes.hpp>

namespace {

struct Input {
    const uint8_t* p;
    size_t n;
    uint8_t byte() {
        if (!n)
            return 0;
        --n;
        return *p++;
    }
    int16_t i16() { return static_cast<int16_t>(byte() | byte() << 8); }
};

void require(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "C API contract broken: %s (last error: %s)\n", what, zt_last_error());
        std::abort();
    }
}

void check_status(zt_status s) {
    require(s == ZT_OK || s == ZT_ERR_INVALID || s == ZT_ERR_DEVICE || s == ZT_ERR_IO ||
                s == ZT_ERR_TIMEOUT || s == ZT_ERR_NOMEM || s == ZT_ERR_INTERNAL,
            "status outside zt_status");
    require(s == ZT_OK || zt_last_error()[0] != '\0', "an error without a message");
    require(s != ZT_ERR_INTERNAL, "ZT_ERR_INTERNAL (an unexpected exception)");
}

// A stride near the line's size: short by a little, exact, or longer.
ptrdiff_t stride_near(Input& in, ptrdiff_t line) {
    const uint8_t b = in.byte();
    switch (b % 4) {
        case 0:
            return line;
        case 1:
            return line - 1 - b / 4 % 8;
        case 2:
            return line + b / 4;
        default:
            return static_cast<ptrdiff_t>(in.i16());
    }
}

size_t buffer_size(ptrdiff_t stride, ptrdiff_t line, int h) {
    if (stride < line)
        return static_cast<size_t>(line) * static_cast<size_t>(h);
    return static_cast<size_t>(stride) * static_cast<size_t>(h - 1) + static_cast<size_t>(line);
}

void read_planes(const zt_planes& p, unsigned mask) {
    volatile unsigned sum = 0;
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; x += 7) {
            if (p.blur)
                sum = sum + p.blur[y * p.blur_stride + x];
            if (p.mag)
                sum = sum + p.mag[y * (p.mag_stride / 2) + x];
            if (p.theta)
                sum = sum + p.theta[y * (p.theta_stride / 2) + x];
        }
    require(!(mask & ZT_PLANE_MAG) || p.mag, "mag plane asked for but missing");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    Input in{data, size};
    zt_accel_config c;
    zt_accel_config_init(&c);
    const uint8_t kind = in.byte();
    if (kind % 8 == 7) {
        // an int outside the enumerators, as a C caller can store
        const int bad = kind;
        std::memcpy(&c.backend, &bad, sizeof bad);
    } else {
        c.backend = ZT_BACKEND_CPU;
    }
    if (kind % 16 == 15)
        c.struct_size = kind % 3;
    const uint8_t wb = in.byte(), hb = in.byte();
    // Small frames keep each input fast: a size the CPU backend takes is
    // folded back into the small range (large valid frames are slow, not
    // different), and an int16 above 2048 becomes a side just past the
    // backend's limit (zt::kCpuMaxSide), so that check is fuzzed without a
    // large frame. Too small and negative sizes are kept as they come.
    auto dim = [&](uint8_t b, int mod) {
        int v = b < 250 ? b : in.i16();
        if (b >= 250 && v > 2048)
            return zt::kCpuMaxSide + 1 + v % 1000;
        if (v >= ZT_MIN_WIDTH)
            v = 16 + v % mod;
        return v;
    };
    c.width = dim(wb, 48);
    c.height = dim(hb, 40);
    const uint8_t sb = in.byte();
    c.in_stride = sb < 128 ? 0 : stride_near(in, c.width);
    const uint8_t sig = in.byte();
    c.sigma_centi = sig < 240 ? sig : in.i16();
    const uint8_t pl = in.byte();
    c.planes = pl < 224 ? 1 + pl % 7 : pl % 16;
    const uint8_t fl = in.byte();
    c.in_flight = 1 + fl % 4 - (fl > 250 ? 5 : 0);
    c.timeout_ms = in.byte() < 5 ? 0 : 1000;

    require(zt_accel_open(nullptr, nullptr) == ZT_ERR_INVALID, "open(NULL)");
    zt_accel* acc = nullptr;
    const zt_status so = zt_accel_open(&c, &acc);
    check_status(so);
    if (so != ZT_OK) {
        require(acc == nullptr, "failed open left an accelerator");
        return 0;
    }
    const int w = c.width, h = c.height;
    std::vector<zt_output*> held;
    int queued = 0;
    while (in.n) {
        const uint8_t op = in.byte();
        switch (op % 9) {
            case 0: {  // process into caller planes
                const ptrdiff_t s = stride_near(in, w);
                std::vector<uint8_t> frame(buffer_size(s, w, h), op);
                const uint8_t mask = in.byte();
                const ptrdiff_t bs = stride_near(in, w), ms = stride_near(in, 2 * w),
                                ts = stride_near(in, 2 * w);
                std::vector<uint8_t> b(buffer_size(bs, w, h));
                std::vector<uint16_t> m(buffer_size(ms, 2 * w, h) / 2 + 1),
                    t(buffer_size(ts, 2 * w, h) / 2 + 1);
                zt_planes_out o;
                zt_planes_out_init(&o);
                if (mask & 1) {
                    o.blur = b.data();
                    o.blur_stride = bs;
                }
                if (mask & 2) {
                    o.mag = m.data();
                    o.mag_stride = ms;
                }
                if (mask & 4) {
                    o.theta = t.data();
                    o.theta_stride = ts;
                }
                const zt_status st = zt_accel_process(acc, frame.data(), s, &o);
                check_status(st);
                // 16-bit planes: a line's worth, in whole pixels
                const bool bad_stride = s < w || ((mask & 1) && bs < w) ||
                                        ((mask & 2) && (ms < 2 * w || ms % 2)) ||
                                        ((mask & 4) && (ts < 2 * w || ts % 2));
                require(!(st == ZT_OK && bad_stride), "process accepted a short stride");
                break;
            }
            case 1: {  // queue a memory frame
                const ptrdiff_t s = stride_near(in, w);
                std::vector<uint8_t> frame(buffer_size(s, w, h), op);
                const zt_status st = zt_accel_queue(acc, frame.data(), s, op);
                check_status(st);
                require(!(st == ZT_OK && s < w), "queue accepted a short stride");
                queued += st == ZT_OK;
                break;
            }
            case 2: {  // queue a dmabuf: a memfd of some size, or a bad fd
                // only with nothing in flight, so its output is the next one
                // and the fd can be closed after it (the frame's lifetime)
                if (queued || held.size() >= static_cast<size_t>(c.in_flight))
                    break;
                const uint8_t k = in.byte();
                const ptrdiff_t s = stride_near(in, w);
                int fd = -1;
                size_t fsize = 0;
                if (k & 1) {
                    fd = memfd_create("zt-fuzz", MFD_CLOEXEC);
                    const size_t want = buffer_size(s < w ? w : s, w, h);
                    fsize = k & 2 ? want : want / 2;
                    if (fd < 0 || ftruncate(fd, static_cast<off_t>(fsize)) != 0)
                        std::abort();
                }
                const size_t offset = k & 4 ? k : 0;
                const zt_status st = zt_accel_queue_dmabuf(acc, fd, offset, s, op);
                check_status(st);
                require(
                    !(st == ZT_OK && (s < w || fd < 0 || offset + buffer_size(s, w, h) > fsize)),
                    "queue_dmabuf accepted a bad frame");
                if (st == ZT_OK) {
                    zt_output* o = nullptr;
                    const zt_status sd = zt_accel_dequeue(acc, -1, &o);
                    check_status(sd);
                    if (sd == ZT_OK)
                        held.push_back(o);
                }
                if (fd >= 0)
                    close(fd);
                break;
            }
            case 3: {  // dequeue
                zt_output* o = nullptr;
                const zt_status st = zt_accel_dequeue(acc, queued ? -1 : 0, &o);
                check_status(st);
                require((st == ZT_OK) == (o != nullptr), "dequeue status and output disagree");
                if (st == ZT_OK) {
                    --queued;
                    held.push_back(o);
                }
                break;
            }
            case 4: {  // release one held output (twice sometimes: must be harmless)
                if (held.empty())
                    break;
                const size_t i = in.byte() % held.size();
                zt_output_release(held[i]);
                if (op & 16)
                    zt_output_release(held[i]);
                held.erase(held.begin() + static_cast<std::ptrdiff_t>(i));
                break;
            }
            case 5: {  // read a held output's planes, fds and cookie
                if (held.empty())
                    break;
                zt_output* o = held[in.byte() % held.size()];
                zt_planes p;
                zt_planes_init(&p);
                const zt_status st = zt_output_planes(o, &p);
                check_status(st);
                require(st == ZT_OK && p.width == w && p.height == h, "output_planes");
                read_planes(p, c.planes);
                zt_output_fd(o, in.byte());
                zt_output_cookie(o);
                break;
            }
            case 6: {  // stats with a struct_size from the input
                // any struct_size up to the memory given (older and newer
                // callers): a valid status, nothing written past it
                alignas(zt_accel_stats) uint8_t mem[256] = {};
                auto* s = reinterpret_cast<zt_accel_stats*>(mem);
                s->struct_size = in.byte() < 128 ? sizeof *s : in.byte();
                check_status(zt_accel_stats_get(acc, s));
                break;
            }
            case 7: {  // NULL arguments
                uint8_t px[16] = {};
                zt_planes_out o;
                zt_planes_out_init(&o);
                zt_output* out = nullptr;
                zt_planes p;
                zt_planes_init(&p);
                require(zt_accel_process(acc, nullptr, w, &o) == ZT_ERR_INVALID, "process NULL");
                require(zt_accel_process(acc, px, w, nullptr) == ZT_ERR_INVALID, "process NULL");
                require(zt_accel_process(nullptr, px, w, &o) == ZT_ERR_INVALID, "process NULL");
                require(zt_accel_queue(acc, nullptr, w, 0) == ZT_ERR_INVALID, "queue NULL");
                require(zt_accel_queue(nullptr, px, w, 0) == ZT_ERR_INVALID, "queue NULL");
                require(zt_accel_dequeue(acc, 0, nullptr) == ZT_ERR_INVALID, "dequeue NULL");
                require(zt_accel_dequeue(nullptr, 0, &out) == ZT_ERR_INVALID, "dequeue NULL");
                require(zt_accel_stats_get(acc, nullptr) == ZT_ERR_INVALID, "stats NULL");
                require(zt_output_planes(nullptr, &p) == ZT_ERR_INVALID, "planes NULL");
                require(zt_output_fd(nullptr, ZT_PLANE_MAG) == -1, "fd NULL");
                require(zt_accel_poll_fd(nullptr) == -1, "poll_fd NULL");
                zt_output_release(nullptr);
                zt_accel_close(nullptr);
                break;
            }
            default:
                zt_accel_description(acc);
                zt_accel_backend(acc);
                zt_accel_poll_fd(acc);
                break;
        }
    }
    // close with outputs held and frames queued: releases everything
    zt_accel_close(acc);
    return 0;
}
