// zt::Accelerator over the CPU backend: synchronous, pipelined, zero-copy
// plumbing and bad arguments; the V4L2 backend's discovery and argument
// errors on this host (which has no zynqtag device: the VM bench proves the
// device paths, tests/vm-accel).
#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <linux/videodev2.h>

#include <cstring>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include <zynqtag/accel.hpp>
#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/dmabuf.hpp>
#include <zynqtag/error.hpp>

namespace {

using zt::AccelConfig;
using zt::Accelerator;
using zt::BackendKind;

zt::Image<uint8_t> random_frame(int w, int h, unsigned seed) {
    zt::Image<uint8_t> img(w, h);
    std::mt19937 rng(seed);
    // Smooth structure plus noise, so gradients take many values.
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.view().at(x, y) =
                static_cast<uint8_t>(((x * 7 + y * 3) ^ (x * y >> 5)) + (rng() & 31));
    return img;
}

zt::PlaneSet reference(const zt::GrayView& in, int sigma_centi) {
    zt::PlaneSet p;
    p.resize(in.width, in.height);
    zt_blur_coefs k;
    zt_blur_coefs_from_sigma(static_cast<uint32_t>(sigma_centi), &k);
    zt::planes_reference(in, k, p.out());
    return p;
}

template <class A, class B>
bool same_plane(const A& a, const B& b) {
    if (a.width != b.width || a.height != b.height || a.empty() || b.empty())
        return false;
    for (int y = 0; y < a.height; ++y)
        if (std::memcmp(a.row(y), b.row(y), static_cast<std::size_t>(a.width) * sizeof(*a.data)))
            return false;
    return true;
}

bool same_planes(const zt::PlanesIn& got, const zt::PlaneSet& want,
                 unsigned mask = zt::kPlanesAll) {
    const zt::PlanesIn w = want.in();
    if ((mask & zt::kPlaneBlur) ? !same_plane(got.blur, w.blur) : !got.blur.empty())
        return false;
    if ((mask & zt::kPlaneMag) ? !same_plane(got.mag, w.mag) : !got.mag.empty())
        return false;
    if ((mask & zt::kPlaneTheta) ? !same_plane(got.theta, w.theta) : !got.theta.empty())
        return false;
    return true;
}

AccelConfig cpu_config(int w = 640, int h = 480) {
    AccelConfig c;
    c.backend = BackendKind::Cpu;
    c.width = w;
    c.height = h;
    return c;
}

template <class E>
std::string message_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const E& e) {
        return e.what();
    }
    return "<no exception>";
}

TEST(AccelCpu, SyncMatchesReferenceAcrossSizesStridesSigmas) {
    // 3256 wide: beyond the FPGA core's line buffers, the CPU takes it
    const int sizes[][2] = {{640, 480}, {16, 16}, {97, 33}, {2048, 20}, {333, 211}, {3256, 20}};
    const int sigmas[] = {0, 80, 200};
    unsigned seed = 1;
    for (const auto& s : sizes) {
        for (int sigma : sigmas) {
            AccelConfig c = cpu_config(s[0], s[1]);
            c.sigma_centi = sigma;
            auto acc = Accelerator::open(c);
            ASSERT_EQ(acc->kind(), BackendKind::Cpu);
            // A frame with a stride wider than its line.
            zt::Image<uint8_t> wide(s[0] + 13, s[1]);
            auto src = random_frame(s[0] + 13, s[1], seed++);
            wide = std::move(src);
            zt::GrayView in{wide.data(), s[0], s[1], wide.stride()};
            const auto want = reference(in, sigma);
            zt::PlaneSet got;
            got.resize(s[0], s[1]);
            acc->process(in, got.out());
            EXPECT_TRUE(same_planes(got.in(), want)) << s[0] << "x" << s[1] << " sigma " << sigma;
            zt::Output o = acc->process(in);
            EXPECT_TRUE(same_planes(o.planes(), want)) << s[0] << "x" << s[1] << " sigma " << sigma;
            EXPECT_EQ(o.dmabuf_fd(zt::kPlaneMag), -1);
        }
    }
}

TEST(AccelCpu, PlaneMaskComputesOnlyWhatIsAsked) {
    for (unsigned mask :
         {unsigned(zt::kPlaneBlur), unsigned(zt::kPlanesGradient), unsigned(zt::kPlaneTheta)}) {
        AccelConfig c = cpu_config(128, 64);
        c.planes = mask;
        auto acc = Accelerator::open(c);
        auto f = random_frame(128, 64, 7);
        const auto want = reference(f.view(), c.sigma_centi);
        zt::Output o = acc->process(f.view());
        EXPECT_TRUE(same_planes(o.planes(), want, mask)) << "mask " << mask;
    }
}

TEST(AccelCpu, PipelinedInOrderWithCookiesPollAndSlots) {
    AccelConfig c = cpu_config();
    c.in_flight = 3;
    auto acc = Accelerator::open(c);
    EXPECT_EQ(acc->free_slots(), 3);
    zt::Image<uint8_t> frames[5];
    zt::PlaneSet want[5];
    for (int i = 0; i < 5; ++i) {
        frames[i] = random_frame(640, 480, 100 + i);
        want[i] = reference(frames[i].view(), c.sigma_centi);
    }
    // Nothing queued: dequeue returns at once, even with a long timeout.
    EXPECT_FALSE(acc->dequeue(5000).has_value());

    for (int i = 0; i < 3; ++i)
        acc->queue(frames[i].view(), 1000 + i);
    // The frame is copied at queue time: scribbling on it changes nothing.
    std::memset(frames[0].data(), 0, frames[0].bytes());
    EXPECT_EQ(acc->queued(), 3);
    EXPECT_EQ(acc->free_slots(), 0);
    EXPECT_THROW(acc->queue(frames[3].view(), 1003), zt::Error);

    pollfd p{acc->poll_fd(), POLLIN, 0};
    ASSERT_EQ(::poll(&p, 1, 5000), 1);
    EXPECT_TRUE(p.revents & POLLIN);
    for (int i = 0; i < 3; ++i) {
        auto o = acc->dequeue(-1);
        ASSERT_TRUE(o.has_value());
        EXPECT_EQ(o->cookie(), 1000u + i);
        EXPECT_TRUE(same_planes(o->planes(), want[i])) << "frame " << i;
        // While held, an Output keeps its slot.
        EXPECT_EQ(acc->free_slots(), i);
    }
    EXPECT_EQ(acc->free_slots(), 3);
    EXPECT_EQ(acc->stats().frames, 3u);
    EXPECT_EQ(acc->stats().copied_inputs, 3u);
}

TEST(AccelCpu, EventLoopKeepsInFlightFull) {
    AccelConfig c = cpu_config(320, 240);
    auto acc = Accelerator::open(c);
    zt::Image<uint8_t> frames[4];
    zt::PlaneSet want[4];
    for (int i = 0; i < 4; ++i) {
        frames[i] = random_frame(320, 240, 200 + i);
        want[i] = reference(frames[i].view(), c.sigma_centi);
    }
    int sent = 0, got = 0, bad = 0;
    const int total = 60;
    while (got < total) {
        while (sent < total && acc->free_slots() > 0) {
            acc->queue(frames[sent % 4].view(), static_cast<uint64_t>(sent));
            ++sent;
        }
        pollfd p{acc->poll_fd(), POLLIN, 0};
        ASSERT_GE(::poll(&p, 1, 5000), 1);
        while (auto o = acc->dequeue(0)) {
            bad += o->cookie() != static_cast<uint64_t>(got) ||
                   !same_planes(o->planes(), want[got % 4]);
            ++got;
        }
    }
    EXPECT_EQ(bad, 0);
    EXPECT_EQ(acc->stats().frames, static_cast<uint64_t>(total));
}

TEST(AccelCpu, ProcessWhileFramesQueuedIsRefused) {
    auto acc = Accelerator::open(cpu_config(64, 64));
    auto f = random_frame(64, 64, 3);
    acc->queue(f.view(), 1);
    zt::PlaneSet out;
    out.resize(64, 64);
    EXPECT_THROW(acc->process(f.view(), out.out()), zt::InvalidArgument);
    EXPECT_TRUE(acc->dequeue(-1).has_value());
    EXPECT_NO_THROW(acc->process(f.view(), out.out()));
}

TEST(AccelCpu, BadArgumentsGiveClearErrors) {
    AccelConfig c = cpu_config(64, 64);
    c.width = 8;
    EXPECT_NE(message_of<zt::InvalidArgument>([&] { Accelerator::open(c); }).find("8x64"),
              std::string::npos);
    c = cpu_config(64, 64);
    c.in_flight = 0;
    EXPECT_THROW(Accelerator::open(c), zt::InvalidArgument);
    c = cpu_config(64, 64);
    c.sigma_centi = 201;
    EXPECT_THROW(Accelerator::open(c), zt::InvalidArgument);
    c = cpu_config(64, 64);
    c.planes = 0;
    EXPECT_THROW(Accelerator::open(c), zt::InvalidArgument);
    c = cpu_config(64, 64);
    c.planes = 8;
    EXPECT_THROW(Accelerator::open(c), zt::InvalidArgument);

    auto acc = Accelerator::open(cpu_config(64, 64));
    auto f = random_frame(64, 64, 9);
    auto small = random_frame(32, 64, 9);
    EXPECT_NE(message_of<zt::InvalidArgument>([&] { acc->queue(small.view(), 0); }).find("32x64"),
              std::string::npos);
    zt::GrayView narrow{f.data(), 64, 64, 40};
    EXPECT_NE(message_of<zt::InvalidArgument>([&] { acc->queue(narrow, 0); }).find("stride 40"),
              std::string::npos);
    EXPECT_THROW(acc->queue(zt::GrayView{}, 0), zt::InvalidArgument);
    zt::PlaneSet out;
    out.resize(64, 32);  // wrong height
    EXPECT_THROW(acc->process(f.view(), out.out()), zt::InvalidArgument);
    EXPECT_EQ(acc->free_slots(), 2);  // no failed call took a slot
}

// Frames larger than the FPGA core's line buffers: auto takes the CPU and says
// why, v4l2 refuses naming the limit.
TEST(AccelCpu, FramesBeyondTheCoreGoToTheCpu) {
    AccelConfig c = cpu_config(3256, 40);
    c.backend = BackendKind::Auto;
    auto acc = Accelerator::open(c);
    EXPECT_EQ(acc->kind(), BackendKind::Cpu);
    EXPECT_NE(acc->description().find("3256x40 is larger than the FPGA core's 2048x2048"),
              std::string::npos)
        << acc->description();
    c.backend = BackendKind::V4l2;
    const std::string m = message_of<zt::InvalidArgument>([&] { Accelerator::open(c); });
    EXPECT_NE(m.find("larger than the FPGA core's 2048x2048"), std::string::npos) << m;
    c = cpu_config(70000, 16);
    EXPECT_NE(message_of<zt::InvalidArgument>([&] { Accelerator::open(c); }).find("70000x16"),
              std::string::npos);
}

TEST(AccelCpu, ClosedFdAndNonDmabufFd) {
    auto acc = Accelerator::open(cpu_config(64, 64));
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    ::close(fds[0]);
    ::close(fds[1]);
    const zt::DmabufFrame closed{fds[0], 0, 64, 64, 64};
    const std::string m = message_of<zt::DeviceError>([&] { acc->queue(closed, 0); });
    EXPECT_NE(m.find("dmabuf fd " + std::to_string(fds[0])), std::string::npos) << m;
    EXPECT_NE(m.find("fstat"), std::string::npos) << m;
    EXPECT_NE(m.find(std::strerror(EBADF)), std::string::npos) << m;
    EXPECT_EQ(acc->free_slots(), 2);

    // A memfd maps like a dmabuf but is not one: DMA_BUF_IOCTL_SYNC fails and
    // the frame comes back as an error naming that ioctl; the slot is freed.
    const int mfd = ::memfd_create("not-a-dmabuf", MFD_CLOEXEC);
    ASSERT_GE(mfd, 0);
    ASSERT_EQ(::ftruncate(mfd, 64 * 64), 0);
    acc->queue(zt::DmabufFrame{mfd, 0, 64, 64, 64}, 5);
    const std::string m2 = message_of<zt::DeviceError>([&] { acc->dequeue(-1); });
    EXPECT_NE(m2.find("DMA_BUF_IOCTL_SYNC"), std::string::npos) << m2;
    EXPECT_EQ(acc->free_slots(), 2);
    EXPECT_EQ(acc->stats().import_cache_misses, 1u);  // mapped once, kept in the cache
    // Too small for the frame: refused before anything is queued.
    const int tiny = ::memfd_create("tiny", MFD_CLOEXEC);
    ASSERT_EQ(::ftruncate(tiny, 100), 0);
    EXPECT_THROW(acc->queue(zt::DmabufFrame{tiny, 0, 64, 64, 64}, 6), zt::InvalidArgument);
    ::close(mfd);
    ::close(tiny);
}

TEST(AccelV4l2OnHost, DiscoveryAndNodeErrorsNameDeviceAndIoctl) {
    AccelConfig c = cpu_config(64, 64);
    c.backend = BackendKind::V4l2;
    c.device = "/dev/null";
    std::string m = message_of<zt::DeviceError>([&] { Accelerator::open(c); });
    EXPECT_NE(m.find("/dev/null: VIDIOC_QUERYCAP"), std::string::npos) << m;
    EXPECT_NE(m.find(std::strerror(ENOTTY)), std::string::npos) << m;

    c.device = "/dev/video-does-not-exist";
    m = message_of<zt::DeviceError>([&] { Accelerator::open(c); });
    EXPECT_NE(m.find("/dev/video-does-not-exist: open"), std::string::npos) << m;
    EXPECT_NE(m.find(std::strerror(ENOENT)), std::string::npos) << m;

    // auto falls back to the CPU and says why.
    c.backend = BackendKind::Auto;
    c.device = "/dev/null";
    auto acc = Accelerator::open(c);
    EXPECT_EQ(acc->kind(), BackendKind::Cpu);
    EXPECT_NE(acc->description().find("/dev/null: VIDIOC_QUERYCAP"), std::string::npos)
        << acc->description();
    EXPECT_NE(acc->description().find("using cpu"), std::string::npos) << acc->description();
}

// The name of the first /dev/video* node whose driver is zynqtag, or "".
std::string zynqtag_node() {
    for (int i = 0; i < 64; ++i) {
        const std::string path = "/dev/video" + std::to_string(i);
        const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
        if (fd < 0)
            continue;
        v4l2_capability cap{};
        const bool is_zt = ::ioctl(fd, VIDIOC_QUERYCAP, &cap) == 0 &&
                           std::strcmp(reinterpret_cast<const char*>(cap.driver), "zynqtag") == 0;
        ::close(fd);
        if (is_zt)
            return path;
    }
    return "";
}

// Without a zynqtag device (other video devices do not matter) auto falls
// back to the CPU and says so, and v4l2 refuses.
TEST(AccelV4l2OnHost, AutoWithoutDeviceFallsBackToCpu) {
    const std::string node = zynqtag_node();
    if (!node.empty())
        GTEST_SKIP() << node << " is a zynqtag device: auto picks it (the VM bench checks that)";
    AccelConfig c = cpu_config(64, 64);
    c.backend = BackendKind::Auto;
    auto a2 = Accelerator::open(c);
    EXPECT_EQ(a2->kind(), BackendKind::Cpu);
    EXPECT_NE(a2->description().find("no video device with driver 'zynqtag'"), std::string::npos)
        << a2->description();
    c.backend = BackendKind::V4l2;
    EXPECT_THROW(Accelerator::open(c), zt::DeviceError);
}

TEST(AccelCpu, OutputOutlivesItsAccelerator) {
    auto acc = Accelerator::open(cpu_config(64, 48));
    auto f = random_frame(64, 48, 12);
    const auto want = reference(f.view(), acc->config().sigma_centi);
    zt::Output o = acc->process(f.view());
    acc.reset();  // the Output keeps the backend (and its buffers) alive
    EXPECT_TRUE(same_planes(o.planes(), want));
    o.release();
    EXPECT_FALSE(o.valid());
}

TEST(Allocators, MissingDevicesGiveClearErrors) {
    const std::string m2 =
        message_of<zt::DeviceError>([] { zt::DmaHeapAllocator a("no-such-heap"); });
    EXPECT_NE(m2.find("/dev/dma_heap/no-such-heap: open"), std::string::npos) << m2;
    EXPECT_NE(m2.find(std::strerror(ENOENT)), std::string::npos) << m2;
    const std::string m3 = message_of<zt::DeviceError>([] { zt::DrmDumbAllocator a("/dev/null"); });
    EXPECT_NE(m3.find("/dev/null: DRM_IOCTL_VERSION"), std::string::npos) << m3;
    EXPECT_THROW(zt::DmabufMap(-1, 4096, zt::DmabufMap::kRead), zt::DeviceError);
}

TEST(Allocators, NoVgemGivesClearError) {
    const std::string vgem = zt::DrmDumbAllocator::find("vgem");
    if (!vgem.empty())
        GTEST_SKIP() << vgem << " is a vgem device (the VM bench uses it)";
    const std::string m = message_of<zt::DeviceError>([] { zt::DrmDumbAllocator a; });
    EXPECT_NE(m.find("no DRM device with driver 'vgem'"), std::string::npos) << m;
}

TEST(AccelBackendNames, RoundTrip) {
    for (auto k : {BackendKind::Auto, BackendKind::V4l2, BackendKind::Cpu})
        EXPECT_EQ(zt::backend_from_string(zt::to_string(k)), k);
    EXPECT_THROW(zt::backend_from_string("gpu"), zt::InvalidArgument);
}

}  // namespace
