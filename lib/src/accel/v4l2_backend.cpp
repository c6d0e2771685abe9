// The V4L2 backend of zt::Accelerator: the zynqtag mem2mem driver.
//
// Shape (after libcamera's V4L2M2MDevice): one open of the node is one m2m
// context with an OUTPUT queue (GREY frames in) and a CAPTURE queue (planes
// out). The driver gives one capture format per context, so the magnitude +
// theta planes (V4L2_PIX_FMT_ZT_MAGTHETA) and the blurred GREY plane come
// from two contexts fed with the same input dmabuf; the m2m scheduler shares
// the one core between them.
//
// Buffer modes, explicit:
//  - OUTPUT queues import dmabufs only (V4L2_MEMORY_DMABUF). Indices
//    0..in_flight-1 carry the library's own input buffers: MMAP buffers of a
//    third, non-streaming context of the same device, exported with
//    VIDIOC_EXPBUF, so they are exactly what the device can use. Memory
//    frames are copied into them; so are dmabufs the device refuses (the
//    fallback). Indices in_flight.. carry imported dmabufs, cached by inode so
//    a camera's buffer keeps its index and the kernel keeps its mapping.
//  - CAPTURE queues allocate (MMAP) in_flight buffers, export every plane
//    (EXPBUF) and map the exported dmabufs; Outputs read them between
//    DMA_BUF_IOCTL_SYNC START and END. The planes are read by the CPU (the
//    detector reads up to 16 MB of them per frame), so when the driver
//    allows cache hints (V4L2_BUF_CAP_SUPPORTS_MMAP_CACHE_HINTS, kernel
//    6.1+) they are allocated cached: REQBUFS with
//    V4L2_MEMORY_FLAG_NON_COHERENT. vb2 then invalidates them for the CPU
//    at DQBUF (vb2-dma-contig's dmabuf begin/end_cpu_access do nothing, so
//    that invalidate is the one that counts); they are queued with
//    V4L2_BUF_FLAG_NO_CACHE_CLEAN, since the CPU never writes them and
//    has no dirty lines to clean. OUTPUT buffers stay coherent (written
//    once, write-combined): an imported dmabuf is mapped once and not
//    synced per job by vb2-dma-contig, so a cached one would need a clean
//    the importer never does.
// Every wait is a poll with the remaining timeout; the nodes are non-blocking.
#include <fcntl.h>
#include <poll.h>
#include <sys/epoll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <linux/zynqtag.h>
#include <zynqtag/regs.h>
#include <zynqtag/dmabuf.hpp>
#include <zynqtag/error.hpp>

#include "accel/backend.hpp"
#include "accel/v4l2_device.hpp"

namespace zt::detail {
namespace {

using Clock = std::chrono::steady_clock;

constexpr uint32_t kOut = V4L2_BUF_TYPE_VIDEO_OUTPUT_MPLANE;
constexpr uint32_t kCap = V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE;

int remaining_ms(Clock::time_point deadline) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    return left > 0 ? static_cast<int>(left) : 0;
}

std::string q_name(const char* ioctl, uint32_t type) {
    return std::string(ioctl) + (type == kOut ? "(OUTPUT)" : "(CAPTURE)");
}

void open_zynqtag_node(const V4l2Node& n) {
    if (n.driver() != ZYNQTAG_DRIVER_NAME)
        n.fail("VIDIOC_QUERYCAP: driver is '" + n.driver() + "', not '" ZYNQTAG_DRIVER_NAME "'",
               ENODEV);
    if (!n.is_m2m_mplane() || !n.has_streaming())
        n.fail("VIDIOC_QUERYCAP: not a multi-planar mem2mem streaming device", ENODEV);
}

// S_FMT on the OUTPUT queue: GREY width x height, bytesperline `stride` (0:
// the driver's choice). The driver corrects rather than rejects; a corrected
// size or stride is a size the device cannot take.
v4l2_pix_format_mplane set_output_format(const V4l2Node& n, int w, int h, std::ptrdiff_t stride) {
    v4l2_format f{};
    f.type = kOut;
    f.fmt.pix_mp.width = static_cast<uint32_t>(w);
    f.fmt.pix_mp.height = static_cast<uint32_t>(h);
    f.fmt.pix_mp.pixelformat = V4L2_PIX_FMT_GREY;
    f.fmt.pix_mp.field = V4L2_FIELD_NONE;
    f.fmt.pix_mp.num_planes = 1;
    f.fmt.pix_mp.plane_fmt[0].bytesperline = static_cast<uint32_t>(stride);
    n.xioctl(VIDIOC_S_FMT, &f, "VIDIOC_S_FMT(OUTPUT)");
    const auto& p = f.fmt.pix_mp;
    if (p.width != static_cast<uint32_t>(w) || p.height != static_cast<uint32_t>(h))
        throw InvalidArgument(n.path() + ": VIDIOC_S_FMT(OUTPUT): the device cannot take " +
                              std::to_string(w) + "x" + std::to_string(h) + " (it adjusted it to " +
                              std::to_string(p.width) + "x" + std::to_string(p.height) + ")");
    if (p.pixelformat != V4L2_PIX_FMT_GREY || p.num_planes != 1)
        throw InvalidArgument(n.path() + ": VIDIOC_S_FMT(OUTPUT): GREY was not accepted (got " +
                              fourcc_str(p.pixelformat) + ")");
    if (stride && p.plane_fmt[0].bytesperline != static_cast<uint32_t>(stride))
        throw InvalidArgument(n.path() + ": VIDIOC_S_FMT(OUTPUT): the device cannot take stride " +
                              std::to_string(stride) + " (it adjusted it to " +
                              std::to_string(p.plane_fmt[0].bytesperline) +
                              "; strides must be multiples of " + std::to_string(ZT_HW_ALIGN) +
                              ")");
    return p;
}

class V4l2Backend final : public Backend {
  public:
    V4l2Backend(const AccelConfig& cfg, const std::string& path) : Backend(cfg) {
        const int n = cfg.in_flight;
        // Contexts: magnitude+theta first (if asked), then blur (if asked).
        if (cfg.planes & kPlanesGradient)
            add_context(path, V4L2_PIX_FMT_ZT_MAGTHETA);
        if (cfg.planes & kPlaneBlur)
            add_context(path, V4L2_PIX_FMT_GREY);
        const V4l2Node& n0 = ctx_[0].node;
        description_ = "v4l2 " + path + " (" + n0.driver() + ", " + n0.bus_info() +
                       (ctx_[0].cap_cached ? ", cached planes" : ", uncached planes") + ")";

        // The library's own input buffers, from a non-streaming context.
        alloc_ = V4l2Node(path);
        open_zynqtag_node(alloc_);
        set_output_format(alloc_, cfg.width, cfg.height, in_bpl_);
        v4l2_requestbuffers rb{};
        rb.count = static_cast<uint32_t>(n);
        rb.type = kOut;
        rb.memory = V4L2_MEMORY_MMAP;
        alloc_.xioctl(VIDIOC_REQBUFS, &rb, "VIDIOC_REQBUFS(OUTPUT, MMAP, allocator)");
        if (rb.count < static_cast<uint32_t>(n))
            alloc_.fail("VIDIOC_REQBUFS(OUTPUT, MMAP): got " + std::to_string(rb.count) +
                            " buffers, need " + std::to_string(n),
                        ENOMEM);
        for (int i = 0; i < n; ++i) {
            LibBuf& b = lib_[i];
            b.fd = export_plane(alloc_, kOut, i, 0);
            b.size = dmabuf_size(b.fd.get());
            b.map = DmabufMap(b.fd.get(), b.size, DmabufMap::kReadWrite);
        }

        imports_.resize(static_cast<std::size_t>(import_slots_));
        for (int i = 0; i < import_slots_; ++i)
            imports_[static_cast<std::size_t>(i)].index = n + i;

        for (int c = 0; c < nctx_; ++c) {
            for (uint32_t type : {kOut, kCap}) {
                uint32_t t = type;
                ctx_[c].node.xioctl(VIDIOC_STREAMON, &t, q_name("VIDIOC_STREAMON", type).c_str());
            }
            ctx_[c].streaming = true;
        }
        if (nctx_ > 1) {
            epoll_ = UniqueFD(::epoll_create1(EPOLL_CLOEXEC));
            if (!epoll_)
                throw DeviceError(path, "epoll_create1", errno);
            for (int c = 0; c < nctx_; ++c) {
                epoll_event ev{};
                ev.events = EPOLLIN;
                ev.data.u32 = static_cast<uint32_t>(c);
                if (::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, ctx_[c].node.fd(), &ev) < 0)
                    throw DeviceError(path, "epoll_ctl(ADD)", errno);
            }
        }
    }

    ~V4l2Backend() override {
        for (int c = 0; c < nctx_; ++c) {
            if (!ctx_[c].streaming)
                continue;
            for (uint32_t type : {kCap, kOut}) {
                uint32_t t = type;
                // Returns every buffer; fails only when the device is gone,
                // and then the buffers are gone with it.
                (void)ctx_[c].node.ioctl(VIDIOC_STREAMOFF, &t);
            }
        }
    }

    BackendKind kind() const override { return BackendKind::V4l2; }
    int poll_fd() const override { return nctx_ > 1 ? epoll_.get() : ctx_[0].node.fd(); }

  protected:
    void do_queue_memory(int slot, const GrayView& in) override {
        copy_into_lib(slot, in);
        ++stats_.copied_inputs;
        queue_slot(slot, lib_[slot].fd.get(), lib_[slot].size, slot);
    }

    void do_queue_dmabuf(int slot, const DmabufFrame& in) override {
        struct stat st {};
        if (::fstat(in.fd, &st) < 0)
            throw DeviceError("dmabuf fd " + std::to_string(in.fd), "fstat", errno);
        const std::size_t size = dmabuf_size(in.fd);
        const std::size_t need =
            in.offset + static_cast<std::size_t>(in.stride) * static_cast<std::size_t>(in.height);
        if (need > size)
            throw InvalidArgument(description_ + ": dmabuf fd " + std::to_string(in.fd) +
                                  " holds " + std::to_string(size) + " bytes, the " +
                                  std::to_string(in.width) + "x" + std::to_string(in.height) +
                                  " frame with stride " + std::to_string(in.stride) + " needs " +
                                  std::to_string(need));
        // Layouts the device cannot read in place: copy (counted).
        if (in.stride != in_bpl_) {
            fallback(slot, in, size,
                     ctx_[0].node.path() + ": dmabuf stride " + std::to_string(in.stride) +
                         " differs from the OUTPUT bytesperline " + std::to_string(in_bpl_) +
                         " (open the accelerator with in_stride = " + std::to_string(in.stride) +
                         ")");
            return;
        }
        Import& imp = import_for(st);
        const int r = qbuf_output(ctx_[0], in.fd, size, imp.index, in.offset);
        if (r == -ENODEV || r == -EIO)  // the device, not the buffer
            ctx_[0].node.fail("VIDIOC_QBUF(OUTPUT, DMABUF fd " + std::to_string(in.fd) + ")", -r);
        if (r < 0) {
            imp.ino = 0;  // the index holds nothing usable now
            fallback(slot, in, size,
                     ctx_[0].node.path() + ": VIDIOC_QBUF(OUTPUT, DMABUF fd " +
                         std::to_string(in.fd) + "): " + std::strerror(-r) +
                         ": the device cannot import this buffer (it must be physically "
                         "contiguous): copying it");
            return;
        }
        // busy counts the OUTPUT queues holding the index (one per context).
        ++imp.busy;
        ctx_[0].out_index[slot] = imp.index;
        for (int c = 1; c < nctx_; ++c) {
            if (int r2 = qbuf_output(ctx_[c], in.fd, size, imp.index, in.offset); r2 < 0)
                ctx_[c].node.fail("VIDIOC_QBUF(OUTPUT, DMABUF fd " + std::to_string(in.fd) + ")",
                                  -r2);
            ++imp.busy;
            ctx_[c].out_index[slot] = imp.index;
        }
        queue_captures(slot);
        ++stats_.zero_copy_inputs;
    }

    bool do_wait(int slot, int timeout_ms, PlanesIn& planes, int fds[3], uint32_t& seq) override {
        const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
        int quiet_errors = 0;
        for (;;) {
            bool all = true;
            bool progress = false;
            for (int c = 0; c < nctx_; ++c) {
                Ctx& x = ctx_[c];
                while (!x.done[slot]) {
                    if (!dqbuf_capture(x))
                        break;
                    progress = true;
                }
                all = all && x.done[slot];
            }
            if (all)
                break;
            const int left = remaining_ms(deadline);
            if (left == 0)
                return false;
            const short rev = wait_any(left);
            if (rev & (POLLERR | POLLHUP)) {
                // Errors show on the next DQBUF; a node that keeps flagging
                // POLLERR without giving a buffer is not coming back.
                if (!progress && ++quiet_errors > 2)
                    ctx_[0].node.fail("poll: POLLERR with frames queued (device removed?)", EIO);
            }
        }
        reclaim_outputs();
        bool failed = false;
        for (int c = 0; c < nctx_; ++c) {
            failed = failed || ctx_[c].error[slot];
            ctx_[c].done[slot] = false;
            ctx_[c].error[slot] = false;
        }
        if (failed) {
            ++stats_.frame_errors;
            ctx_[0].node.fail("VIDIOC_DQBUF(CAPTURE): frame returned with V4L2_BUF_FLAG_ERROR",
                              EIO);
        }
        seq = ctx_[0].seq[slot];
        planes = {};
        fds[0] = fds[1] = fds[2] = -1;
        for (int c = 0; c < nctx_; ++c) {
            Ctx& x = ctx_[c];
            CapBuf& b = x.cap[slot];
            for (int p = 0; p < x.cap_planes; ++p)
                b.map[p].begin(DmabufMap::kRead);
            if (x.cap_fourcc == V4L2_PIX_FMT_GREY) {
                planes.blur = {b.map[0].data(), cfg_.width, cfg_.height, x.cap_bpl[0]};
                fds[0] = b.fd[0].get();
            } else {
                if (cfg_.planes & kPlaneMag) {
                    planes.mag = {reinterpret_cast<const uint16_t*>(b.map[0].data()), cfg_.width,
                                  cfg_.height, x.cap_bpl[0]};
                    fds[1] = b.fd[0].get();
                }
                if (cfg_.planes & kPlaneTheta) {
                    planes.theta = {reinterpret_cast<const uint16_t*>(b.map[1].data()), cfg_.width,
                                    cfg_.height, x.cap_bpl[1]};
                    fds[2] = b.fd[1].get();
                }
            }
        }
        return true;
    }

    void do_release(int slot) noexcept override {
        for (int c = 0; c < nctx_; ++c) {
            Ctx& x = ctx_[c];
            for (int p = 0; p < x.cap_planes; ++p) {
                try {
                    x.cap[slot].map[p].end(DmabufMap::kRead);
                } catch (const Error&) {
                    // Device gone: nothing to flush for a read-only access.
                }
            }
        }
    }

  private:
    struct CapBuf {
        UniqueFD fd[2];
        DmabufMap map[2];
    };
    struct Ctx {
        V4l2Node node;
        uint32_t cap_fourcc = 0;
        int cap_planes = 0;
        std::ptrdiff_t cap_bpl[2] = {0, 0};
        bool streaming = false;
        bool cap_cached = false;  // CAPTURE buffers are CPU-cached (cache hints)
        CapBuf cap[kMaxSlots];
        bool done[kMaxSlots] = {};
        bool error[kMaxSlots] = {};
        uint32_t seq[kMaxSlots] = {};
        int out_index[kMaxSlots] = {};  // OUTPUT index queued for each slot
        int out_queued = 0;             // OUTPUT buffers not yet dequeued
        bool out_busy[2 * kMaxSlots] = {};
    };
    struct LibBuf {
        UniqueFD fd;
        std::size_t size = 0;
        DmabufMap map;
    };
    struct Import {
        dev_t dev = 0;
        ino_t ino = 0;
        int index = 0;
        int busy = 0;  // queued on the OUTPUT queues
        uint64_t last_use = 0;
    };

    void add_context(const std::string& path, uint32_t cap_fourcc) {
        Ctx& x = ctx_[nctx_];
        x.node = V4l2Node(path);
        open_zynqtag_node(x.node);
        const auto out = set_output_format(x.node, cfg_.width, cfg_.height, cfg_.in_stride);
        in_bpl_ = out.plane_fmt[0].bytesperline;

        v4l2_format f{};
        f.type = kCap;
        f.fmt.pix_mp.width = static_cast<uint32_t>(cfg_.width);
        f.fmt.pix_mp.height = static_cast<uint32_t>(cfg_.height);
        f.fmt.pix_mp.pixelformat = cap_fourcc;
        f.fmt.pix_mp.field = V4L2_FIELD_NONE;
        f.fmt.pix_mp.num_planes = cap_fourcc == V4L2_PIX_FMT_GREY ? 1 : ZYNQTAG_MAGTHETA_NUM_PLANES;
        x.node.xioctl(VIDIOC_S_FMT, &f, "VIDIOC_S_FMT(CAPTURE)");
        const auto& p = f.fmt.pix_mp;
        if (p.pixelformat != cap_fourcc || p.width != static_cast<uint32_t>(cfg_.width) ||
            p.height != static_cast<uint32_t>(cfg_.height) ||
            p.num_planes != f.fmt.pix_mp.num_planes)
            throw InvalidArgument(x.node.path() + ": VIDIOC_S_FMT(CAPTURE): asked " +
                                  fourcc_str(cap_fourcc) + " " + std::to_string(cfg_.width) + "x" +
                                  std::to_string(cfg_.height) + ", the device set " +
                                  fourcc_str(p.pixelformat) + " " + std::to_string(p.width) + "x" +
                                  std::to_string(p.height) + " with " +
                                  std::to_string(p.num_planes) + " plane(s)");
        const int planes = cap_fourcc == V4L2_PIX_FMT_GREY ? 1 : 2;
        const int bpp = cap_fourcc == V4L2_PIX_FMT_GREY ? 1 : 2;
        if (p.num_planes != planes)
            throw InvalidArgument(
                x.node.path() + ": VIDIOC_S_FMT(CAPTURE): " + fourcc_str(cap_fourcc) + " with " +
                std::to_string(p.num_planes) + " planes, expected " + std::to_string(planes));
        x.cap_fourcc = cap_fourcc;
        x.cap_planes = planes;
        for (int i = 0; i < planes; ++i) {
            x.cap_bpl[i] = p.plane_fmt[i].bytesperline;
            if (x.cap_bpl[i] < static_cast<std::ptrdiff_t>(cfg_.width) * bpp)
                throw InvalidArgument(x.node.path() + ": VIDIOC_S_FMT(CAPTURE): plane " +
                                      std::to_string(i) + " bytesperline " +
                                      std::to_string(x.cap_bpl[i]) + " cannot hold a line");
        }

        v4l2_control ctl{};
        ctl.id = V4L2_CID_ZYNQTAG_BLUR_SIGMA;
        ctl.value = cfg_.sigma_centi;
        x.node.xioctl(VIDIOC_S_CTRL, &ctl, "VIDIOC_S_CTRL(V4L2_CID_ZYNQTAG_BLUR_SIGMA)");

        const int n = cfg_.in_flight;
        v4l2_requestbuffers rb{};
        rb.count = static_cast<uint32_t>(n + cfg_.import_slots);
        rb.type = kOut;
        rb.memory = V4L2_MEMORY_DMABUF;
        x.node.xioctl(VIDIOC_REQBUFS, &rb, "VIDIOC_REQBUFS(OUTPUT, DMABUF)");
        if (rb.count < static_cast<uint32_t>(n + 1))
            x.node.fail("VIDIOC_REQBUFS(OUTPUT, DMABUF): got " + std::to_string(rb.count) +
                            " buffers, need at least " + std::to_string(n + 1),
                        ENOMEM);
        import_slots_ =
            std::min(static_cast<int>(rb.count) - n, std::min(cfg_.import_slots, kMaxSlots));
        if (nctx_ > 0)
            import_slots_ = std::min(import_slots_, imports_count_);
        imports_count_ = import_slots_;

        // Cached CAPTURE planes when the queue takes the hint (REQBUFS
        // with count 0 reports the queue's capabilities).
        rb = {};
        rb.type = kCap;
        rb.memory = V4L2_MEMORY_MMAP;
        x.node.xioctl(VIDIOC_REQBUFS, &rb, "VIDIOC_REQBUFS(CAPTURE, MMAP, 0)");
        const bool hints = (rb.capabilities & V4L2_BUF_CAP_SUPPORTS_MMAP_CACHE_HINTS) != 0;
        rb = {};
        rb.count = static_cast<uint32_t>(n);
        rb.type = kCap;
        rb.memory = V4L2_MEMORY_MMAP;
        rb.flags = hints && cfg_.cached_planes ? V4L2_MEMORY_FLAG_NON_COHERENT : 0;
        x.node.xioctl(VIDIOC_REQBUFS, &rb, "VIDIOC_REQBUFS(CAPTURE, MMAP)");
        x.cap_cached = (rb.flags & V4L2_MEMORY_FLAG_NON_COHERENT) != 0;
        if (rb.count < static_cast<uint32_t>(n))
            x.node.fail("VIDIOC_REQBUFS(CAPTURE, MMAP): got " + std::to_string(rb.count) +
                            " buffers, need " + std::to_string(n),
                        ENOMEM);
        for (int i = 0; i < n; ++i) {
            for (int pl = 0; pl < planes; ++pl) {
                CapBuf& b = x.cap[i];
                b.fd[pl] = export_plane(x.node, kCap, i, pl);
                b.map[pl] = DmabufMap(b.fd[pl].get(), 0, DmabufMap::kRead);
            }
        }
        ++nctx_;
    }

    static UniqueFD export_plane(const V4l2Node& n, uint32_t type, int index, int plane) {
        v4l2_exportbuffer e{};
        e.type = type;
        e.index = static_cast<uint32_t>(index);
        e.plane = static_cast<uint32_t>(plane);
        e.flags = O_RDWR | O_CLOEXEC;
        n.xioctl(VIDIOC_EXPBUF, &e, q_name("VIDIOC_EXPBUF", type).c_str());
        return UniqueFD(e.fd);
    }

    // Copies a frame into the library's input buffer of `slot`.
    void copy_into_lib(int slot, const GrayView& in) {
        LibBuf& b = lib_[slot];
        wait_output_free(slot);
        DmabufAccess access(b.map, DmabufMap::kWrite);
        const std::size_t line = static_cast<std::size_t>(in.width);
        for (int y = 0; y < in.height; ++y)
            std::memcpy(b.map.data() + static_cast<std::ptrdiff_t>(y) * in_bpl_, in.row(y), line);
    }

    void fallback(int slot, const DmabufFrame& in, std::size_t size, const std::string& why) {
        {
            DmabufMap src(in.fd, size, DmabufMap::kRead);
            DmabufAccess access(src, DmabufMap::kRead);
            copy_into_lib(slot, GrayView{src.data() + in.offset, in.width, in.height, in.stride});
        }
        ++stats_.import_fallbacks;
        stats_.last_fallback = why;
        queue_slot(slot, lib_[slot].fd.get(), lib_[slot].size, slot);
    }

    // Queues the library buffer / an input on every context, then captures.
    void queue_slot(int slot, int fd, std::size_t size, int index) {
        for (int c = 0; c < nctx_; ++c) {
            if (int r = qbuf_output(ctx_[c], fd, size, index); r < 0)
                ctx_[c].node.fail(
                    "VIDIOC_QBUF(OUTPUT, DMABUF library buffer " + std::to_string(index) + ")", -r);
            ctx_[c].out_index[slot] = index;
        }
        queue_captures(slot);
    }

    // The driver reads the frame at data_offset (OUTPUT planes only).
    int qbuf_output(Ctx& x, int fd, std::size_t size, int index, std::size_t offset = 0) {
        v4l2_plane pl{};
        pl.m.fd = fd;
        pl.length = static_cast<uint32_t>(size);
        pl.data_offset = static_cast<uint32_t>(offset);
        pl.bytesused = static_cast<uint32_t>(offset + static_cast<std::size_t>(in_bpl_) *
                                                          static_cast<std::size_t>(cfg_.height));
        v4l2_buffer b{};
        b.type = kOut;
        b.memory = V4L2_MEMORY_DMABUF;
        b.index = static_cast<uint32_t>(index);
        b.field = V4L2_FIELD_NONE;
        b.m.planes = &pl;
        b.length = 1;
        const int r = x.node.ioctl(VIDIOC_QBUF, &b);
        if (r == 0) {
            x.out_busy[index] = true;
            ++x.out_queued;
        }
        return r;
    }

    void queue_captures(int slot) {
        for (int c = 0; c < nctx_; ++c) {
            Ctx& x = ctx_[c];
            v4l2_plane pl[2] = {};
            v4l2_buffer b{};
            b.type = kCap;
            b.memory = V4L2_MEMORY_MMAP;
            b.index = static_cast<uint32_t>(slot);
            b.m.planes = pl;
            b.length = static_cast<uint32_t>(x.cap_planes);
            // never written by the CPU: nothing to clean for the device
            if (x.cap_cached)
                b.flags = V4L2_BUF_FLAG_NO_CACHE_CLEAN;
            x.done[slot] = false;
            x.error[slot] = false;
            x.node.xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF(CAPTURE)");
        }
    }

    // One ready CAPTURE buffer of a context, if any (non-blocking).
    bool dqbuf_capture(Ctx& x) {
        v4l2_plane pl[2] = {};
        v4l2_buffer b{};
        b.type = kCap;
        b.memory = V4L2_MEMORY_MMAP;
        b.m.planes = pl;
        b.length = static_cast<uint32_t>(x.cap_planes);
        const int r = x.node.ioctl(VIDIOC_DQBUF, &b);
        if (r == -EAGAIN)
            return false;
        if (r < 0)
            x.node.fail("VIDIOC_DQBUF(CAPTURE)", -r);
        if (b.index >= static_cast<uint32_t>(cfg_.in_flight))
            x.node.fail("VIDIOC_DQBUF(CAPTURE): unexpected buffer index " + std::to_string(b.index),
                        EIO);
        x.done[b.index] = true;
        x.error[b.index] = (b.flags & V4L2_BUF_FLAG_ERROR) != 0;
        x.seq[b.index] = b.sequence;
        return true;
    }

    // Dequeues finished OUTPUT buffers of every context (non-blocking).
    void reclaim_outputs() {
        for (int c = 0; c < nctx_; ++c) {
            Ctx& x = ctx_[c];
            while (x.out_queued > 0) {
                v4l2_plane pl{};
                v4l2_buffer b{};
                b.type = kOut;
                b.memory = V4L2_MEMORY_DMABUF;
                b.m.planes = &pl;
                b.length = 1;
                const int r = x.node.ioctl(VIDIOC_DQBUF, &b);
                if (r == -EAGAIN)
                    break;
                if (r < 0)
                    x.node.fail("VIDIOC_DQBUF(OUTPUT)", -r);
                --x.out_queued;
                if (b.index < 2 * kMaxSlots)
                    x.out_busy[b.index] = false;
                for (auto& imp : imports_)
                    if (imp.index == static_cast<int>(b.index) && imp.busy > 0)
                        --imp.busy;
            }
        }
    }

    // The library buffer of `slot` may still sit on an OUTPUT queue when the
    // frame's capture finished first: wait (bounded) until it is dequeued.
    void wait_output_free(int slot) {
        const auto deadline = Clock::now() + std::chrono::milliseconds(cfg_.timeout_ms);
        for (;;) {
            reclaim_outputs();
            bool busy = false;
            for (int c = 0; c < nctx_; ++c)
                busy = busy || ctx_[c].out_busy[slot];
            if (!busy)
                return;
            const int left = remaining_ms(deadline);
            if (left == 0)
                throw Timeout(ctx_[0].node.path() + ": OUTPUT buffer " + std::to_string(slot) +
                              " not returned within " + std::to_string(cfg_.timeout_ms) + " ms");
            for (int c = 0; c < nctx_; ++c)
                if (ctx_[c].out_busy[slot])
                    ctx_[c].node.wait(POLLOUT, left);
        }
    }

    Import& import_for(const struct stat& st) {
        reclaim_outputs();
        Import* victim = nullptr;
        for (auto& imp : imports_) {
            if (imp.ino == st.st_ino && imp.dev == st.st_dev && imp.ino != 0 && imp.busy == 0) {
                imp.last_use = ++use_clock_;
                return imp;
            }
        }
        for (auto& imp : imports_)
            if (imp.busy == 0 && (!victim || imp.last_use < victim->last_use))
                victim = &imp;
        if (!victim)
            throw Error(description_ + ": all " + std::to_string(imports_.size()) +
                        " import indices are queued");
        victim->dev = st.st_dev;
        victim->ino = st.st_ino;
        victim->last_use = ++use_clock_;
        ++stats_.import_cache_misses;
        return *victim;
    }

    short wait_any(int timeout_ms) {
        if (nctx_ == 1)
            return ctx_[0].node.wait(POLLIN, timeout_ms);
        pollfd p[2];
        for (int c = 0; c < nctx_; ++c)
            p[c] = {ctx_[c].node.fd(), POLLIN, 0};
        int r;
        do {
            r = ::poll(p, static_cast<nfds_t>(nctx_), timeout_ms);
        } while (r < 0 && errno == EINTR);
        if (r < 0)
            ctx_[0].node.fail("poll", errno);
        return static_cast<short>(p[0].revents | p[1].revents);
    }

    Ctx ctx_[2];
    int nctx_ = 0;
    V4l2Node alloc_;
    LibBuf lib_[kMaxSlots];
    std::vector<Import> imports_;
    int import_slots_ = 0;
    int imports_count_ = 0;
    uint64_t use_clock_ = 0;
    std::ptrdiff_t in_bpl_ = 0;
    UniqueFD epoll_;
};

std::string read_line(const std::string& path) {
    std::ifstream f(path);
    std::string s;
    std::getline(f, s);
    return s;
}

}  // namespace

std::unique_ptr<Backend> make_v4l2_backend(const AccelConfig& cfg, const std::string& path) {
    return std::make_unique<V4l2Backend>(cfg, path);
}

std::string find_zynqtag_device(std::string& reason) {
    std::string seen;
    // sysfs names first (cheap, no open), then QUERYCAP to confirm.
    for (const std::string& name : video_node_names()) {
        const std::string sys = read_line("/sys/class/video4linux/" + name + "/name");
        const std::string dev = "/dev/" + name;
        try {
            V4l2Node node(dev);
            if (node.driver() == ZYNQTAG_DRIVER_NAME && node.is_m2m_mplane())
                return dev;
            seen += (seen.empty() ? "" : ", ") + dev + " (" + node.driver() + ")";
        } catch (const Error& e) {
            seen += (seen.empty() ? "" : ", ") + dev + " (" + (sys.empty() ? "?" : sys) +
                    ": cannot open: " + e.what() + ")";
        }
    }
    reason = "no video device with driver '" ZYNQTAG_DRIVER_NAME "'" +
             (seen.empty() ? std::string(" (no /dev/video* nodes)") : " among " + seen);
    return {};
}

}  // namespace zt::detail
