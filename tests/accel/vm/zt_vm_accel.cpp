// zt-vm-accel: the accelerator API against the zynqtag driver's hardware
// model, inside the QEMU guest of the VM bench (tests/vm/guest.d/accel.sh).
// Cross-built for armhf with the library only (no GTest, no OpenCV).
//
//   zt-vm-accel all            sync + pipelined bit-exact vs CPU, vivid camera
//                              zero-copy, vgem fallback, dma-heap, unbind under
//                              a running pipeline and rebind
//   zt-vm-accel stream         pipelined frames until the device fails: exit 3
//                              after a reported error (the rmmod test), 1 on a
//                              wrong frame
//   zt-vm-accel sync           one bit-exact check (after module reload)
//   zt-vm-accel bench          fps and latency, v4l2 and cpu, sync and pipelined
//
// Environment (set by the bench): ZT_VIDEO, ZT_VIVID, ZT_PDEV.
// Every check prints "check <name>: PASS|FAIL <detail>"; exit 0 when all pass.
#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <linux/videodev2.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <string>
#include <vector>

#include <zynqtag/zynqtag.h>
#include <zynqtag/accel.hpp>
#include <zynqtag/camera_source.hpp>
#include <zynqtag/dmabuf.hpp>
#include <zynqtag/error.hpp>

// Counts heap allocations, to check that steady-state frames make none.
#include "../../common/count_new.hpp"

namespace {

int g_failures = 0;
int g_checks = 0;
int g_skips = 0;

void check(bool ok, const std::string& name, const std::string& detail = {}) {
    ++g_checks;
    g_failures += !ok;
    std::printf("check %s: %s%s%s\n", name.c_str(), ok ? "PASS" : "FAIL", detail.empty() ? "" : " ",
                detail.c_str());
    std::fflush(stdout);
}

// A check that cannot run here: reported as SKIP with the reason, never as a
// pass (accel.sh forwards these lines to the bench's results).
void skip(const std::string& name, const std::string& reason) {
    ++g_skips;
    std::printf("check %s: SKIP %s\n", name.c_str(), reason.c_str());
    std::fflush(stdout);
}

std::string env(const char* name) {
    const char* v = std::getenv(name);
    return v ? v : "";
}

zt::Image<uint8_t> test_frame(int w, int h, unsigned seed) {
    zt::Image<uint8_t> img(w, h);
    std::mt19937 rng(seed);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            // Edges at several angles plus noise.
            const int v = ((x / 16 + y / 12) & 1) * 160 + ((x * 3 + y * 5) & 63) + (rng() & 15);
            img.view().at(x, y) = static_cast<uint8_t>(v);
        }
    return img;
}

template <class T>
long diff_plane(const zt::PlaneView<const T>& a, const zt::PlaneView<const T>& b) {
    if (a.empty() != b.empty())
        return -1;
    if (a.empty())
        return 0;
    long n = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            n += a.at(x, y) != b.at(x, y);
    return n;
}

// Differing pixels between two plane sets, over all planes (-1: a plane
// present in one and not the other).
long diff_planes(const zt::PlanesIn& a, const zt::PlanesIn& b) {
    long d = 0;
    for (long v :
         {diff_plane(a.blur, b.blur), diff_plane(a.mag, b.mag), diff_plane(a.theta, b.theta)}) {
        if (v < 0)
            return -1;
        d += v;
    }
    return d;
}

zt::AccelConfig config(zt::BackendKind kind, int w, int h) {
    zt::AccelConfig c;
    c.backend = kind;
    c.width = w;
    c.height = h;
    if (kind == zt::BackendKind::V4l2)
        c.device = env("ZT_VIDEO");
    c.timeout_ms = 5000;  // the model runs in an emulated CPU
    return c;
}

void cpu_planes(const zt::GrayView& in, int sigma, unsigned mask, zt::PlaneSet& out) {
    zt::AccelConfig c = config(zt::BackendKind::Cpu, in.width, in.height);
    c.sigma_centi = sigma;
    c.planes = mask;
    auto cpu = zt::Accelerator::open(c);
    out.resize(in.width, in.height);
    zt::Output o = cpu->process(in);
    zt::PlanesOut dst = out.out();
    if (!(mask & zt::kPlaneBlur))
        dst.blur = {};
    if (!(mask & zt::kPlaneMag))
        dst.mag = {};
    if (!(mask & zt::kPlaneTheta))
        dst.theta = {};
    o.copy_to(dst);
}

zt::PlanesIn masked_in(const zt::PlaneSet& p, unsigned mask) {
    zt::PlanesIn in = p.in();
    if (!(mask & zt::kPlaneBlur))
        in.blur = {};
    if (!(mask & zt::kPlaneMag))
        in.mag = {};
    if (!(mask & zt::kPlaneTheta))
        in.theta = {};
    return in;
}

// ------------------------------------------------------------------ checks

void check_discovery() {
    zt::AccelConfig c = config(zt::BackendKind::Auto, 640, 480);
    c.device.clear();
    auto acc = zt::Accelerator::open(c);
    check(acc->kind() == zt::BackendKind::V4l2 &&
              acc->description().find(env("ZT_VIDEO")) != std::string::npos,
          "auto_picks_device", acc->description());
}

void check_sync() {
    struct Case {
        int w, h, sigma;
        unsigned mask;
    };
    const Case cases[] = {{640, 480, 80, zt::kPlanesAll},      {640, 480, 0, zt::kPlanesAll},
                          {640, 480, 200, zt::kPlanesAll},     {97, 33, 80, zt::kPlanesAll},
                          {2048, 16, 80, zt::kPlanesGradient}, {16, 2048, 150, zt::kPlaneBlur},
                          {320, 240, 80, zt::kPlaneTheta}};
    unsigned seed = 1;
    for (const Case& k : cases) {
        const std::string name = "sync_bitexact_" + std::to_string(k.w) + "x" +
                                 std::to_string(k.h) + "_sigma" + std::to_string(k.sigma) +
                                 "_planes" + std::to_string(k.mask);
        try {
            zt::AccelConfig c = config(zt::BackendKind::V4l2, k.w, k.h);
            c.sigma_centi = k.sigma;
            c.planes = k.mask;
            auto acc = zt::Accelerator::open(c);
            auto frame = test_frame(k.w, k.h, seed++);
            zt::PlaneSet want;
            cpu_planes(frame.view(), k.sigma, k.mask, want);
            zt::Output o = acc->process(frame.view());
            const long d = diff_planes(o.planes(), masked_in(want, k.mask));
            bool fds = true;
            if (k.mask & zt::kPlaneMag)
                fds = fds && o.dmabuf_fd(zt::kPlaneMag) >= 0;
            if (k.mask & zt::kPlaneBlur)
                fds = fds && o.dmabuf_fd(zt::kPlaneBlur) >= 0;
            // The copy-out form too.
            zt::PlaneSet got;
            got.resize(k.w, k.h);
            o.release();
            zt::PlanesOut dst = got.out();
            if (!(k.mask & zt::kPlaneBlur))
                dst.blur = {};
            if (!(k.mask & zt::kPlaneMag))
                dst.mag = {};
            if (!(k.mask & zt::kPlaneTheta))
                dst.theta = {};
            acc->process(frame.view(), dst);
            const long d2 = diff_planes(masked_in(got, k.mask), masked_in(want, k.mask));
            check(d == 0 && d2 == 0 && fds, name,
                  "differing pixels " + std::to_string(d) + "/" + std::to_string(d2) +
                      (fds ? "" : ", missing dmabuf fds"));
        } catch (const std::exception& e) {
            check(false, name, e.what());
        }
    }
}

void check_pipelined(int in_flight) {
    const std::string name = "pipelined_bitexact_inflight" + std::to_string(in_flight);
    try {
        zt::AccelConfig c = config(zt::BackendKind::V4l2, 320, 240);
        c.in_flight = in_flight;
        auto acc = zt::Accelerator::open(c);
        const int kinds = 4, total = 24;
        std::vector<zt::Image<uint8_t>> frames;
        std::vector<zt::PlaneSet> want(kinds);
        for (int i = 0; i < kinds; ++i) {
            frames.push_back(test_frame(320, 240, 50 + static_cast<unsigned>(i)));
            cpu_planes(frames.back().view(), c.sigma_centi, zt::kPlanesAll,
                       want[static_cast<std::size_t>(i)]);
        }
        int sent = 0, got = 0, bad = 0, order = 0, max_queued = 0;
        while (got < total) {
            while (sent < total && acc->free_slots() > 0) {
                acc->queue(frames[static_cast<std::size_t>(sent % kinds)].view(),
                           static_cast<uint64_t>(sent));
                ++sent;
            }
            max_queued = std::max(max_queued, acc->queued());
            pollfd p{acc->poll_fd(), POLLIN, 0};
            if (::poll(&p, 1, 5000) != 1)
                throw zt::Timeout("poll_fd not readable within 5 s");
            while (auto o = acc->dequeue(0)) {
                order += o->cookie() != static_cast<uint64_t>(got);
                bad +=
                    diff_planes(o->planes(), want[static_cast<std::size_t>(got % kinds)].in()) != 0;
                ++got;
            }
        }
        const auto st = acc->stats();
        check(bad == 0 && order == 0 && max_queued == in_flight, name,
              std::to_string(total) + " frames, wrong " + std::to_string(bad) + ", out of order " +
                  std::to_string(order) + ", max in flight " + std::to_string(max_queued) +
                  ", copied inputs " + std::to_string(st.copied_inputs));
    } catch (const std::exception& e) {
        check(false, name, e.what());
    }
}

// The planes handed out as dmabuf fds are the planes: map each exported fd
// on its own (with SYNC bracketing) and compare it with the CPU backend.
void check_exported_fds() {
    try {
        zt::AccelConfig c = config(zt::BackendKind::V4l2, 320, 240);
        auto acc = zt::Accelerator::open(c);
        auto frame = test_frame(320, 240, 31);
        zt::PlaneSet want;
        cpu_planes(frame.view(), c.sigma_centi, zt::kPlanesAll, want);
        zt::Output o = acc->process(frame.view());
        long bad = 0;
        struct P {
            unsigned bit;
            std::ptrdiff_t stride;  // the device's bytesperline
            const uint8_t* want;
            std::ptrdiff_t want_stride;
            std::size_t line;
        };
        const auto& v = o.planes();
        const P planes[] = {
            {zt::kPlaneBlur, v.blur.stride, want.blur.data(), want.blur.stride(), 320},
            {zt::kPlaneMag, v.mag.stride, reinterpret_cast<const uint8_t*>(want.mag.data()),
             want.mag.stride(), 640},
            {zt::kPlaneTheta, v.theta.stride, reinterpret_cast<const uint8_t*>(want.theta.data()),
             want.theta.stride(), 640}};
        for (const P& p : planes) {
            zt::DmabufMap map(o.dmabuf_fd(p.bit), 0, zt::DmabufMap::kRead);
            zt::DmabufAccess r(map, zt::DmabufMap::kRead);
            for (int y = 0; y < 240; ++y)
                bad +=
                    std::memcmp(map.data() + y * p.stride, p.want + y * p.want_stride, p.line) != 0;
        }
        check(bad == 0, "exported_plane_fds_hold_the_planes",
              "blur/mag/theta fds " + std::to_string(o.dmabuf_fd(zt::kPlaneBlur)) + "/" +
                  std::to_string(o.dmabuf_fd(zt::kPlaneMag)) + "/" +
                  std::to_string(o.dmabuf_fd(zt::kPlaneTheta)) +
                  " mapped on their own vs the CPU backend: differing lines " +
                  std::to_string(bad));
    } catch (const std::exception& e) {
        check(false, "exported_plane_fds_hold_the_planes", e.what());
    }
}

// The C API on the device: same planes as the C++ CPU backend.
void check_c_api() {
    zt_accel_config cfg;
    zt_accel_config_init(&cfg);
    cfg.backend = ZT_BACKEND_V4L2;
    const std::string dev = env("ZT_VIDEO");
    cfg.device = dev.c_str();
    cfg.width = 320;
    cfg.height = 240;
    cfg.timeout_ms = 5000;
    zt_accel* acc = nullptr;
    if (zt_accel_open(&cfg, &acc) != ZT_OK) {
        check(false, "c_api_on_device", zt_last_error());
        return;
    }
    auto frame = test_frame(320, 240, 32);
    zt::PlaneSet want, got;
    cpu_planes(frame.view(), cfg.sigma_centi, zt::kPlanesAll, want);
    got.resize(320, 240);
    zt_planes_out out;
    zt_planes_out_init(&out);
    out.blur = got.blur.data();
    out.blur_stride = got.blur.stride();
    out.mag = got.mag.data();
    out.mag_stride = got.mag.stride();
    out.theta = got.theta.data();
    out.theta_stride = got.theta.stride();
    const zt_status s1 = zt_accel_process(acc, frame.data(), frame.stride(), &out);
    const zt_status s2 = zt_accel_queue(acc, frame.data(), frame.stride(), 7);
    zt_output* o = nullptr;
    const zt_status s3 = zt_accel_dequeue(acc, -1, &o);
    zt_planes p;
    zt_planes_init(&p);
    long d = -1;
    int fd = -1;
    if (s3 == ZT_OK && zt_output_planes(o, &p) == ZT_OK) {
        zt::PlanesIn in{{p.blur, p.width, p.height, p.blur_stride},
                        {p.mag, p.width, p.height, p.mag_stride},
                        {p.theta, p.width, p.height, p.theta_stride}};
        d = diff_planes(in, want.in());
        fd = zt_output_fd(o, ZT_PLANE_THETA);
        zt_output_release(o);
    }
    const zt_status s4 = zt_accel_queue(acc, frame.data(), 100, 8);  // stride < width
    const std::string err4 = zt_last_error();
    check(s1 == ZT_OK && s2 == ZT_OK && s3 == ZT_OK && d == 0 &&
              diff_planes(got.in(), want.in()) == 0 && fd >= 0 && s4 == ZT_ERR_INVALID,
          "c_api_on_device",
          std::string(zt_accel_description(acc)) + ": differing pixels " + std::to_string(d) +
              ", theta fd " + std::to_string(fd) + ", bad stride -> " + zt_status_str(s4) + " (" +
              err4 + ")");
    zt_accel_close(acc);
}

void check_bad_args() {
    try {
        zt::AccelConfig c = config(zt::BackendKind::V4l2, 640, 480);
        c.in_stride = 650;  // not a multiple of 8: the device corrects it
        std::string m;
        try {
            zt::Accelerator::open(c);
        } catch (const zt::InvalidArgument& e) {
            m = e.what();
        }
        check(m.find("VIDIOC_S_FMT(OUTPUT)") != std::string::npos &&
                  m.find("stride 650") != std::string::npos,
              "bad_stride_rejected", m);
        c.in_stride = 0;
        auto acc = zt::Accelerator::open(c);
        int fds[2];
        if (::pipe(fds) == 0) {
            ::close(fds[0]);
            ::close(fds[1]);
        }
        m.clear();
        try {
            acc->queue(zt::DmabufFrame{fds[0], 0, 640, 640, 480}, 0);
        } catch (const zt::DeviceError& e) {
            m = e.what();
        }
        check(m.find("fstat") != std::string::npos &&
                  m.find(std::strerror(EBADF)) != std::string::npos && acc->free_slots() == 2,
              "closed_fd_rejected", m);
        auto small = test_frame(320, 480, 3);
        m.clear();
        try {
            acc->queue(small.view(), 0);
        } catch (const zt::InvalidArgument& e) {
            m = e.what();
        }
        check(m.find("320x480") != std::string::npos, "wrong_size_rejected", m);
    } catch (const std::exception& e) {
        check(false, "bad_args", e.what());
    }
}

// A dmabuf from an allocator as input: bit-exact, and either in place or a
// counted fallback with its reason.
void run_allocator_input(zt::DmabufAllocator& alloc, const std::string& name,
                         bool expect_fallback) {
    auto buf = alloc.allocate(640, 480, 1);
    auto frame = test_frame(640, 480, 77);
    {
        zt::DmabufMap map(buf.fd.get(), buf.size, zt::DmabufMap::kReadWrite);
        zt::DmabufAccess w(map, zt::DmabufMap::kWrite);
        for (int y = 0; y < 480; ++y)
            std::memcpy(map.data() + y * buf.stride, frame.view().row(y), 640);
    }
    zt::AccelConfig c = config(zt::BackendKind::V4l2, 640, 480);
    c.in_stride = buf.stride;
    auto acc = zt::Accelerator::open(c);
    zt::PlaneSet want;
    cpu_planes(frame.view(), c.sigma_centi, zt::kPlanesAll, want);
    long bad = 0;
    for (int i = 0; i < 3; ++i) {
        zt::Output o = acc->process(zt::DmabufFrame{buf.fd.get(), 0, buf.stride, 640, 480});
        bad += diff_planes(o.planes(), want.in()) != 0;
    }
    const auto st = acc->stats();
    const std::string detail = alloc.name() + ": stride " + std::to_string(buf.stride) +
                               ", zero-copy " + std::to_string(st.zero_copy_inputs) +
                               ", fallbacks " + std::to_string(st.import_fallbacks) +
                               ", wrong frames " + std::to_string(bad) +
                               (st.last_fallback.empty() ? "" : ", reason: " + st.last_fallback);
    if (expect_fallback)
        check(bad == 0 && st.import_fallbacks == 3 && st.zero_copy_inputs == 0 &&
                  st.last_fallback.find("VIDIOC_QBUF(OUTPUT, DMABUF") != std::string::npos &&
                  st.last_fallback.find("cannot import") != std::string::npos,
              name, detail);
    else
        check(bad == 0 && st.import_fallbacks + st.zero_copy_inputs == 3, name, detail);
}

void check_vgem() {
    try {
        zt::DrmDumbAllocator vgem;  // the first DRM node with driver vgem
        run_allocator_input(vgem, "vgem_dumb_buffer_falls_back_with_clear_error", true);
    } catch (const std::exception& e) {
        check(false, "vgem_dumb_buffer_falls_back_with_clear_error", e.what());
    }
}

void check_dma_heaps() {
    const auto heaps = zt::DmaHeapAllocator::available();
    if (heaps.empty()) {
        skip("dma_heap_input", "no /dev/dma_heap heaps in this kernel (" + env("ZT_KERNEL") + ")");
        return;
    }
    for (const auto& h : heaps) {
        try {
            zt::DmaHeapAllocator a(h);
            run_allocator_input(a, "dma_heap_" + h + "_input", false);
        } catch (const std::exception& e) {
            check(false, "dma_heap_" + h + "_input", e.what());
        }
    }
}

// What must happen to each camera format on its way into the accelerator,
// written down here rather than taken from the library (CaptureSource's own
// zero_copy() is checked against it):
//  - GREY and NV12 carry the luma as one plane of 8-bit pixels at the start of
//    the camera's buffer: the accelerator imports that buffer as its input
//    (zero-copy, counted), copies nothing and converts nothing;
//  - YUYV interleaves chroma with the luma: the library extracts the luma into
//    its own buffer (one counted conversion per frame) and the accelerator
//    copies that frame in (one counted copy per frame), importing nothing.
struct CameraFormat {
    uint32_t fourcc;
    const char* name;
    bool zero_copy;
};
constexpr CameraFormat kCameraFormats[] = {
    {V4L2_PIX_FMT_GREY, "GREY", true},
    {V4L2_PIX_FMT_NV12, "NV12", true},
    {V4L2_PIX_FMT_YUYV, "YUYV", false},
};

void check_vivid(const CameraFormat& fmt) {
    const std::string name = std::string("vivid_") + fmt.name + "_into_accelerator";
    try {
        zt::CaptureConfig cc;
        cc.device = env("ZT_VIVID");
        cc.fourcc = fmt.fourcc;
        cc.width = 320;   // small frames keep the hook short (the model runs in QEMU)
        cc.height = 180;  // one of vivid's webcam frame sizes
        cc.buffers = 4;
        cc.timeout_ms = 5000;
        zt::CaptureSource cam(cc);
        zt::AccelConfig c = config(zt::BackendKind::V4l2, cam.width(), cam.height());
        // zero-copy needs the accelerator opened for the camera's line pitch
        c.in_stride = fmt.zero_copy ? cam.luma_stride() : 0;
        c.in_flight = 2;
        auto acc = zt::Accelerator::open(c);
        cam.start();
        const int total = 12;
        int bad = 0;
        for (int i = 0; i < total; ++i) {
            auto f = cam.dequeue(5000);
            if (!f)
                throw zt::Timeout(cam.description() + ": no frame in 5 s");
            cam.queue_into(*acc, *f, static_cast<uint64_t>(i));
            auto o = acc->dequeue(-1);
            if (!o)
                throw zt::Timeout("accelerator: no frame in 5 s");
            zt::PlaneSet want;
            cpu_planes(f->luma, c.sigma_centi, zt::kPlanesAll, want);
            bad += diff_planes(o->planes(), want.in()) != 0;
            o->release();
            cam.requeue(*f);
        }
        cam.stop();
        const auto st = acc->stats();
        const uint64_t n = static_cast<uint64_t>(total);
        const std::string detail =
            cam.description() + ": expected " + (fmt.zero_copy ? "zero-copy" : "copied") +
            ", library says " + (cam.zero_copy() ? "zero-copy" : "copied") + "; " +
            std::to_string(total) + " frames, wrong " + std::to_string(bad) + ", zero-copy " +
            std::to_string(st.zero_copy_inputs) + ", fallbacks " +
            std::to_string(st.import_fallbacks) + ", copied " + std::to_string(st.copied_inputs) +
            ", import cache misses " + std::to_string(st.import_cache_misses) +
            ", luma conversions " + std::to_string(cam.conversions()) +
            (st.last_fallback.empty() ? "" : ", " + st.last_fallback);
        bool ok = bad == 0 && cam.zero_copy() == fmt.zero_copy && st.import_fallbacks == 0;
        if (fmt.zero_copy)
            // Each of the camera's buffers is bound to an OUTPUT index once.
            ok = ok && st.zero_copy_inputs == n && st.copied_inputs == 0 &&
                 cam.conversions() == 0 &&
                 st.import_cache_misses <= static_cast<uint64_t>(cam.buffers());
        else
            ok = ok && st.copied_inputs == n && st.zero_copy_inputs == 0 && cam.conversions() == n;
        check(ok, name, detail);
    } catch (const std::exception& e) {
        check(false, name, e.what());
    }
}

bool write_sysfs(const std::string& path, const std::string& value);

// The point of pipelining: the core works while the CPU does something else
// with the previous frame. The model's finish_late_ms turns each job into a
// core that takes 60 ms of wall time without using the CPU; the caller
// spends 60 ms of CPU on each result (standing in for the detector). Sync
// pays both, pipelined (2 in flight) only the larger.
void check_overlap() {
    const std::string knob = "/sys/kernel/debug/zynqtag/" + env("ZT_PDEV") + "/finish_late_ms";
    if (::access(knob.c_str(), W_OK) != 0) {
        check(false, "pipelined_overlaps_core_and_cpu", "no " + knob);
        return;
    }
    using Clock = std::chrono::steady_clock;
    auto spin = [](int ms) {
        const auto end = Clock::now() + std::chrono::milliseconds(ms);
        volatile unsigned x = 0;
        while (Clock::now() < end)
            x = x + 1;
    };
    try {
        // A small frame, so the model's own computing (CPU time in the guest)
        // is small beside the simulated core time.
        zt::AccelConfig c = config(zt::BackendKind::V4l2, 64, 48);
        c.planes = zt::kPlanesGradient;
        auto acc = zt::Accelerator::open(c);
        auto frame = test_frame(64, 48, 4);
        const int n = 16, core_ms = 60, cpu_ms = 60;
        write_sysfs(knob, std::to_string(core_ms));
        acc->process(frame.view()).release();
        auto t0 = Clock::now();
        for (int i = 0; i < n; ++i) {
            zt::Output o = acc->process(frame.view());
            spin(cpu_ms);
        }
        const double sync_ms =
            std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / n;
        int sent = 0, got = 0;
        t0 = Clock::now();
        while (got < n) {
            while (sent < n && acc->free_slots() > 0)
                acc->queue(frame.view(), static_cast<uint64_t>(sent++));
            if (auto o = acc->dequeue(-1)) {
                o->release();  // its slot goes back to the core before the CPU work
                ++got;
                while (sent < n && acc->free_slots() > 0)
                    acc->queue(frame.view(), static_cast<uint64_t>(sent++));
                spin(cpu_ms);
            }
        }
        const double pipe_ms =
            std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / n;
        write_sysfs(knob, "0");
        char d[200];
        std::snprintf(d, sizeof d,
                      "core %d ms + cpu %d ms per frame: sync %.1f ms/frame, pipelined(2) %.1f "
                      "ms/frame, speed-up %.2f",
                      core_ms, cpu_ms, sync_ms, pipe_ms, sync_ms / pipe_ms);
        // Ideal 2; the bound leaves room for a loaded host.
        check(sync_ms / pipe_ms >= 1.3, "pipelined_overlaps_core_and_cpu", d);
    } catch (const std::exception& e) {
        write_sysfs(knob, "0");
        check(false, "pipelined_overlaps_core_and_cpu", e.what());
    }
}

// Steady state on the device: sync, pipelined, and dmabuf input from the
// camera make no heap allocation after the first frame.
void check_no_alloc() {
    try {
        zt::CaptureConfig cc;
        cc.device = env("ZT_VIVID");
        cc.fourcc = V4L2_PIX_FMT_GREY;
        cc.timeout_ms = 5000;
        zt::CaptureSource cam(cc);
        zt::AccelConfig c = config(zt::BackendKind::V4l2, 640, 480);
        c.in_stride = cam.luma_stride();
        auto acc = zt::Accelerator::open(c);
        auto frame = test_frame(640, 480, 21);
        zt::PlaneSet out;
        out.resize(640, 480);
        cam.start();
        auto one_camera_frame = [&] {
            auto f = cam.dequeue(5000);
            if (!f)
                throw zt::Timeout("camera: no frame");
            cam.queue_into(*acc, *f, 0);
            if (auto o = acc->dequeue(-1))
                o->release();
            cam.requeue(*f);
        };
        // Warm-up: every path once.
        acc->process(frame.view(), out.out());
        one_camera_frame();
        const long before = g_news.load();
        for (int i = 0; i < 5; ++i)
            acc->process(frame.view(), out.out());
        int sent = 0, got = 0;
        while (got < 10) {
            while (sent < 10 && acc->free_slots() > 0)
                acc->queue(frame.view(), static_cast<uint64_t>(sent++));
            if (auto o = acc->dequeue(-1))
                ++got;
        }
        for (int i = 0; i < 5; ++i)
            one_camera_frame();
        const long allocs = g_news.load() - before;
        cam.stop();
        check(allocs == 0, "v4l2_no_heap_allocation_steady_state",
              std::to_string(allocs) + " allocations over 5 sync + 10 pipelined + 5 camera frames");
    } catch (const std::exception& e) {
        check(false, "v4l2_no_heap_allocation_steady_state", e.what());
    }
}

// The model's fault knobs: a job that never finishes comes back (by the
// driver's watchdog) as a failed frame: DeviceError naming the flag, counted,
// the slot freed, the next frame right; a late job makes dequeue time out
// without losing the frame.
void check_faults() {
    const std::string dir = "/sys/kernel/debug/zynqtag/" + env("ZT_PDEV") + "/";
    if (::access((dir + "never_finish").c_str(), W_OK) != 0) {
        check(false, "fault_never_finish_reported", "no " + dir + "never_finish (debugfs?)");
        return;
    }
    try {
        zt::AccelConfig c = config(zt::BackendKind::V4l2, 320, 240);
        c.planes = zt::kPlanesGradient;
        c.timeout_ms = 20000;  // longer than the driver's watchdog
        auto acc = zt::Accelerator::open(c);
        auto frame = test_frame(320, 240, 11);
        zt::PlaneSet want;
        cpu_planes(frame.view(), c.sigma_centi, c.planes, want);
        write_sysfs(dir + "never_finish", "1");
        acc->queue(frame.view(), 0);
        acc->queue(frame.view(), 1);
        std::string m;
        try {
            acc->dequeue(-1);
        } catch (const zt::DeviceError& e) {
            m = e.what();
        }
        auto o = acc->dequeue(-1);
        const bool next_ok =
            o && o->cookie() == 1 && diff_planes(o->planes(), masked_in(want, c.planes)) == 0;
        o.reset();
        const auto st = acc->stats();
        check(m.find("V4L2_BUF_FLAG_ERROR") != std::string::npos && st.frame_errors == 1 &&
                  next_ok && acc->free_slots() == 2,
              "fault_never_finish_reported",
              "error: '" + m + "', frame_errors " + std::to_string(st.frame_errors) +
                  ", next frame " + (next_ok ? "bit-exact" : "WRONG"));

        write_sysfs(dir + "finish_late_ms", "1500");
        acc->queue(frame.view(), 2);
        const bool timed_out = !acc->dequeue(200).has_value();
        auto late = acc->dequeue(-1);
        const bool late_ok = late && late->cookie() == 2 &&
                             diff_planes(late->planes(), masked_in(want, c.planes)) == 0;
        write_sysfs(dir + "finish_late_ms", "0");
        check(timed_out && late_ok, "fault_finish_late_times_out_then_completes",
              std::string("dequeue(200 ms) ") + (timed_out ? "timed out" : "did NOT time out") +
                  ", then the frame came " + (late_ok ? "bit-exact" : "WRONG"));
    } catch (const std::exception& e) {
        write_sysfs(dir + "never_finish", "0");
        write_sysfs(dir + "finish_late_ms", "0");
        check(false, "fault_injection", e.what());
    }
}

bool write_sysfs(const std::string& path, const std::string& value) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0)
        return false;
    const bool ok = ::write(fd, value.data(), value.size()) == static_cast<ssize_t>(value.size());
    ::close(fd);
    return ok;
}

// The number of open file descriptors of this process (-1: no /proc).
int open_fds() {
    DIR* d = ::opendir("/proc/self/fd");
    if (!d)
        return -1;
    int n = 0;
    while (const dirent* e = ::readdir(d))
        n += e->d_name[0] != '.';
    ::closedir(d);
    return n - 1;  // the directory's own fd
}

// Unbind the platform device (the core disappears) under a running pipeline:
// the library reports errors, the program does not crash; rebind works again.
void check_unbind() {
    const std::string pdev = env("ZT_PDEV");
    const std::string drv = "/sys/bus/platform/drivers/zynqtag/";
    if (pdev.empty()) {
        check(false, "unbind_under_pipeline", "ZT_PDEV not set");
        return;
    }
    std::string first_error;
    int frames = 0, errors = 0;
    const int fds_before = open_fds();
    try {
        zt::AccelConfig c = config(zt::BackendKind::V4l2, 640, 480);
        c.timeout_ms = 2000;
        auto acc = zt::Accelerator::open(c);
        auto frame = test_frame(640, 480, 5);
        bool unbound = false;
        for (int i = 0; i < 200 && errors < 5; ++i) {
            try {
                while (acc->free_slots() > 0)
                    acc->queue(frame.view(), static_cast<uint64_t>(i));
                if (auto o = acc->dequeue(-1))
                    ++frames;
            } catch (const zt::Error& e) {
                if (first_error.empty())
                    first_error = e.what();
                ++errors;
            }
            if (i == 10) {
                unbound = write_sysfs(drv + "unbind", pdev);
                if (!unbound)
                    break;
            }
        }
        check(unbound && errors > 0 && !first_error.empty(), "unbind_under_pipeline_reports_errors",
              std::to_string(frames) + " frames, then " + std::to_string(errors) +
                  " errors; first: " + first_error);
        // acc is destroyed here, on a device that is gone.
    } catch (const std::exception& e) {
        check(false, "unbind_under_pipeline_reports_errors", e.what());
    }
    // Destroyed on a device that is gone, the accelerator still gives back
    // every file it held (the node, its dmabuf exports, the poll eventfd).
    const int fds_after = open_fds();
    check(fds_before >= 0 && fds_after == fds_before,
          "accelerator_destroyed_after_unbind_releases_its_files",
          "open fds before " + std::to_string(fds_before) + ", after " + std::to_string(fds_after));
    if (!write_sysfs(drv + "bind", pdev)) {
        check(false, "rebind", "cannot write " + drv + "bind");
        return;
    }
    // The node may come back under another number: rediscover.
    for (int i = 0; i < 50; ++i) {
        zt::AccelConfig c = config(zt::BackendKind::Auto, 640, 480);
        c.device.clear();
        try {
            auto acc = zt::Accelerator::open(c);
            if (acc->kind() == zt::BackendKind::V4l2) {
                auto frame = test_frame(640, 480, 6);
                zt::PlaneSet want;
                cpu_planes(frame.view(), c.sigma_centi, zt::kPlanesAll, want);
                zt::Output o = acc->process(frame.view());
                check(diff_planes(o.planes(), want.in()) == 0, "rebind_then_bitexact",
                      acc->description());
                return;
            }
        } catch (const std::exception& e) {
            std::printf("info: after rebind: %s\n", e.what());
        }
        ::usleep(100000);
    }
    check(false, "rebind_then_bitexact", "no zynqtag device 5 s after bind");
}

// ------------------------------------------------------------------ modes

int mode_stream() {
    // Frames until the device goes away. 3: an error was reported (expected
    // when the module is removed), 1: a wrong frame, 0 never (bounded loop).
    zt::AccelConfig c = config(zt::BackendKind::Auto, 320, 240);
    c.device.clear();
    c.timeout_ms = 2000;
    auto acc = zt::Accelerator::open(c);
    std::printf("stream: %s\n", acc->description().c_str());
    auto frame = test_frame(320, 240, 9);
    zt::PlaneSet want;
    cpu_planes(frame.view(), c.sigma_centi, zt::kPlanesAll, want);
    std::fflush(stdout);
    long frames = 0;
    try {
        for (long i = 0; i < 100000000; ++i) {
            while (acc->free_slots() > 0)
                acc->queue(frame.view(), static_cast<uint64_t>(i));
            if (auto o = acc->dequeue(-1)) {
                if (diff_planes(o->planes(), want.in()) != 0) {
                    std::printf("stream: frame %ld differs from the CPU\n", frames);
                    return 1;
                }
                if (++frames == 1) {
                    // Ready marker for the script (it removes the module now).
                    const int fd = ::open("/tmp/zt-stream.ready", O_CREAT | O_WRONLY, 0644);
                    if (fd >= 0)
                        ::close(fd);
                }
            }
        }
    } catch (const zt::Error& e) {
        std::printf("stream: %ld good frames, then error: %s\n", frames, e.what());
        return 3;
    }
    return 0;
}

using Clock = std::chrono::steady_clock;

void bench_backend(zt::BackendKind kind, int frames) {
    zt::AccelConfig c = config(kind, 640, 480);
    auto acc = zt::Accelerator::open(c);
    auto frame = test_frame(640, 480, 1);
    acc->process(frame.view()).release();  // warm-up
    std::vector<double> lat;
    const auto t0 = Clock::now();
    for (int i = 0; i < frames; ++i) {
        const auto a = Clock::now();
        acc->process(frame.view()).release();
        lat.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
    }
    const double sync_s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::sort(lat.begin(), lat.end());
    const double sync_med = lat[lat.size() / 2];
    // Pipelined: keep in_flight frames queued.
    int sent = 0, got = 0;
    std::vector<Clock::time_point> qt(static_cast<std::size_t>(frames));
    std::vector<double> plat;
    const auto t1 = Clock::now();
    while (got < frames) {
        while (sent < frames && acc->free_slots() > 0) {
            qt[static_cast<std::size_t>(sent)] = Clock::now();
            acc->queue(frame.view(), static_cast<uint64_t>(sent++));
        }
        if (auto o = acc->dequeue(-1)) {
            plat.push_back(std::chrono::duration<double, std::milli>(
                               Clock::now() - qt[static_cast<std::size_t>(o->cookie())])
                               .count());
            ++got;
        }
    }
    const double pipe_s = std::chrono::duration<double>(Clock::now() - t1).count();
    std::sort(plat.begin(), plat.end());
    std::printf(
        "bench %-5s 640x480 sync: %7.2f fps, median latency %7.2f ms | pipelined(%d): "
        "%7.2f fps, median latency %7.2f ms | pipelined/sync %.2f\n",
        zt::to_string(acc->kind()), frames / sync_s, sync_med, c.in_flight, frames / pipe_s,
        plat[plat.size() / 2], sync_s / pipe_s);
}

int mode_bench() {
    for (auto k : {zt::BackendKind::V4l2, zt::BackendKind::Cpu}) {
        try {
            bench_backend(k, 8);
        } catch (const std::exception& e) {
            std::printf("bench %s: %s\n", zt::to_string(k), e.what());
        }
    }
    return 0;
}

int mode_all() {
    std::printf("zt-vm-accel: kernel %s, device %s, vivid %s, platform device %s\n",
                env("ZT_KERNEL").c_str(), env("ZT_VIDEO").c_str(), env("ZT_VIVID").c_str(),
                env("ZT_PDEV").c_str());
    check_discovery();
    check_sync();
    check_pipelined(1);
    check_pipelined(2);
    check_pipelined(4);
    check_bad_args();
    check_exported_fds();
    check_c_api();
    for (const CameraFormat& f : kCameraFormats)
        check_vivid(f);
    check_no_alloc();
    check_vgem();
    check_dma_heaps();
    check_faults();
    check_overlap();
    check_unbind();
    std::printf("zt-vm-accel: %d checks, %d failed, %d skipped\n", g_checks, g_failures, g_skips);
    return g_failures ? 1 : 0;
}

int mode_sync() {
    check_sync();
    return g_failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    const std::string mode = argc > 1 ? argv[1] : "all";
    try {
        if (mode == "all")
            return mode_all();
        if (mode == "stream")
            return mode_stream();
        if (mode == "sync")
            return mode_sync();
        if (mode == "bench")
            return mode_bench();
    } catch (const std::exception& e) {
        std::printf("zt-vm-accel %s: %s\n", mode.c_str(), e.what());
        return 1;
    }
    std::fprintf(stderr, "usage: zt-vm-accel [all|stream|sync|bench]\n");
    return 2;
}
