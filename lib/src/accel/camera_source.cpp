// zt::CaptureSource: a V4L2 capture node streaming MMAP buffers exported as dmabufs.
#include <zynqtag/camera_source.hpp>

#include <fcntl.h>
#include <poll.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include <zynqtag/dmabuf.hpp>
#include <zynqtag/error.hpp>
#include <zynqtag/jpeg_gray.hpp>

#include "accel/v4l2_device.hpp"

namespace zt {

struct CaptureSource::Impl {
    CaptureConfig cfg;
    detail::V4l2Node node;
    std::string description;
    uint32_t type = 0;  // V4L2_BUF_TYPE_VIDEO_CAPTURE(_MPLANE)
    bool mplane = false;
    uint32_t fourcc = 0;
    int num_planes = 1;
    std::ptrdiff_t luma_stride = 0;
    std::size_t luma_size = 0;  // bytes of the luma plane's buffer
    bool in_place = false;
    bool jpeg = false;  // MJPEG / JPEG: decoded into the copy
    bool streaming = false;
    uint64_t conversions = 0;
    uint64_t corrupt = 0;
    char corrupt_reason[256] = "";  // fixed: a corrupt frame allocates nothing
    std::string note;
    std::unique_ptr<JpegGrayDecoder> decoder;

    // Plane 0 mapped through the node itself, for a driver that exports no
    // dmabuf (VIDIOC_EXPBUF unsupported: v4l2loopback, drivers not on vb2);
    // its frames are then always copied, never queued in place.
    struct NodeMap {
        void* addr = nullptr;
        std::size_t len = 0;
        NodeMap() = default;
        NodeMap(NodeMap&& o) noexcept : addr(o.addr), len(o.len) { o.addr = nullptr; }
        NodeMap& operator=(NodeMap&& o) noexcept {
            std::swap(addr, o.addr);
            std::swap(len, o.len);
            return *this;
        }
        ~NodeMap() {
            if (addr)
                ::munmap(addr, len);
        }
    };
    bool exported = true;    // every buffer a dmabuf (else all mapped through the node)
    bool copy_luma = false;  // GREY / NV12 luma copied (no dmabuf to queue in place)

    struct Buf {
        UniqueFD fd;  // exported plane 0 (the luma)
        DmabufMap map;
        NodeMap node_map;
        Image<uint8_t> luma;  // YUYV: extracted luma; MJPEG / JPEG: decoded; or copied
        const uint8_t* data() const {
            return map.mapped() ? map.data() : static_cast<const uint8_t*>(node_map.addr);
        }
        std::size_t size() const { return map.mapped() ? map.size() : node_map.len; }
        void begin() const {
            if (map.mapped())
                map.begin(DmabufMap::kRead);
        }
        void end() const {
            if (map.mapped())
                map.end(DmabufMap::kRead);
        }
    };
    std::vector<Buf> bufs;
    // Buffers handed to the caller and not requeued yet. A videobuf2 driver
    // never dequeues one of them again; v4l2loopback does (its capture side
    // serves the newest written slot whoever holds it), and decoding into a
    // held buffer's copy would change a frame the caller is still reading.
    std::vector<char> held;

    // What VIDIOC_DQBUF said of one buffer.
    struct Dq {
        uint32_t index = 0, sequence = 0, flags = 0;
        uint32_t bytesused = 0, data_offset = 0;  // plane 0
        timeval timestamp{};
    };

    // VIDIOC_DQBUF, waiting at most t ms; false when nothing came.
    bool dq(int t, Dq& out) {
        v4l2_plane pl[VIDEO_MAX_PLANES] = {};
        v4l2_buffer b{};
        b.type = type;
        b.memory = V4L2_MEMORY_MMAP;
        if (mplane) {
            b.m.planes = pl;
            b.length = static_cast<uint32_t>(num_planes);
        }
        int r = node.ioctl(VIDIOC_DQBUF, &b);
        if (r == -EAGAIN) {
            if (node.wait(POLLIN, t) == 0)
                return false;
            r = node.ioctl(VIDIOC_DQBUF, &b);
            if (r == -EAGAIN)
                return false;
        }
        if (r < 0)
            node.fail("VIDIOC_DQBUF", -r);
        if (b.index >= bufs.size())
            node.fail("VIDIOC_DQBUF: buffer index " + std::to_string(b.index) + " out of range",
                      EIO);
        out.index = b.index;
        out.sequence = b.sequence;
        out.flags = b.flags;
        out.timestamp = b.timestamp;
        out.bytesused = mplane ? pl[0].bytesused : b.bytesused;
        out.data_offset = mplane ? pl[0].data_offset : 0;
        return true;
    }

    void qbuf(uint32_t index) {
        v4l2_plane pl[VIDEO_MAX_PLANES] = {};
        v4l2_buffer b{};
        b.type = type;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = index;
        if (mplane) {
            b.m.planes = pl;
            b.length = static_cast<uint32_t>(num_planes);
        }
        node.xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF");
    }

    // The frame of a dequeued buffer, its luma converted; false (the buffer
    // mapped no more) when it cannot be decoded.
    bool fill(const Dq& d, CaptureFrame& f) {
        Buf& buf = bufs[d.index];
        f.index = static_cast<int>(d.index);
        f.sequence = d.sequence;
        f.timestamp_us = static_cast<uint64_t>(d.timestamp.tv_sec) * 1000000u +
                         static_cast<uint64_t>(d.timestamp.tv_usec);
        f.monotonic = (d.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
        f.in_place = in_place;
        f.dmabuf = DmabufFrame{buf.fd.get(), 0, luma_stride, cfg.width, cfg.height};
        buf.begin();
        if (in_place) {
            f.luma = GrayView{buf.map.data(), cfg.width, cfg.height, luma_stride};
        } else if (jpeg) {
            // bytesused counts from the plane's start, data_offset included.
            const std::size_t end = std::min<std::size_t>(d.bytesused, buf.size());
            const std::size_t off = std::min<std::size_t>(d.data_offset, end);
            // uvcvideo hands out frames it knows are damaged with the error
            // flag (its nodrop mode): not worth a decode
            const bool flagged = d.flags & V4L2_BUF_FLAG_ERROR;
            if (flagged || !decoder->decode(buf.data() + off, end - off, buf.luma.view())) {
                buf.end();
                ++corrupt;
                std::snprintf(corrupt_reason, sizeof corrupt_reason, "%s",
                              flagged ? "the camera marked the frame bad (V4L2_BUF_FLAG_ERROR)"
                                      : decoder->reason());
                return false;
            }
            ++conversions;
            f.luma = buf.luma.view();
        } else if (copy_luma) {
            auto dst = buf.luma.view();
            for (int y = 0; y < cfg.height; ++y)
                std::memcpy(dst.row(y), buf.data() + static_cast<std::ptrdiff_t>(y) * luma_stride,
                            static_cast<std::size_t>(cfg.width));
            ++conversions;
            f.luma = buf.luma.view();
        } else {
            // YUYV: Y0 U Y1 V, luma every other byte.
            auto dst = buf.luma.view();
            for (int y = 0; y < cfg.height; ++y) {
                const uint8_t* s = buf.data() + static_cast<std::ptrdiff_t>(y) * luma_stride;
                uint8_t* o = dst.row(y);
                for (int x = 0; x < cfg.width; ++x)
                    o[x] = s[2 * x];
            }
            ++conversions;
            f.luma = buf.luma.view();
        }
        return true;
    }

    std::optional<CaptureFrame> take(int timeout_ms, bool newest, uint64_t* skipped) {
        if (!streaming)
            throw InvalidArgument(description + ": dequeue before start()");
        const int t = timeout_ms < 0 ? cfg.timeout_ms : timeout_ms;
        const int64_t deadline = now_ms() + t;
        for (;;) {
            Dq d;
            if (!dq(static_cast<int>(std::max<int64_t>(0, deadline - now_ms())), d))
                return std::nullopt;
            Dq later;
            while (newest && dq(0, later)) {
                if (!held[d.index])
                    qbuf(d.index);
                if (skipped)
                    ++*skipped;
                d = later;
            }
            if (held[d.index]) {  // the caller's still: skipped, counted, not decoded
                if (skipped)
                    ++*skipped;
                if (now_ms() >= deadline)
                    return std::nullopt;
                continue;
            }
            CaptureFrame f;
            if (fill(d, f)) {
                held[d.index] = 1;
                return f;
            }
            // undecodable: back to the camera, and wait for the next one
            qbuf(d.index);
            if (now_ms() >= deadline)
                return std::nullopt;
        }
    }

    static int64_t now_ms() {
        timespec ts;
        clock_gettime(CLOCK_MONOTONIC, &ts);
        return static_cast<int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1000000;
    }

    int try_format(uint32_t f, v4l2_format& out) {
        v4l2_format fmt{};
        fmt.type = type;
        if (mplane) {
            fmt.fmt.pix_mp.width = static_cast<uint32_t>(cfg.width);
            fmt.fmt.pix_mp.height = static_cast<uint32_t>(cfg.height);
            fmt.fmt.pix_mp.pixelformat = f;
            fmt.fmt.pix_mp.field = V4L2_FIELD_NONE;
        } else {
            fmt.fmt.pix.width = static_cast<uint32_t>(cfg.width);
            fmt.fmt.pix.height = static_cast<uint32_t>(cfg.height);
            fmt.fmt.pix.pixelformat = f;
            fmt.fmt.pix.field = V4L2_FIELD_NONE;
        }
        const int r = node.ioctl(VIDIOC_S_FMT, &fmt);
        out = fmt;
        return r;
    }
};

namespace {

// The device's formats with their frame sizes (VIDIOC_ENUM_FMT, _FRAMESIZES).
std::vector<CaptureOffer> list_offers(const detail::V4l2Node& n, uint32_t type) {
    std::vector<CaptureOffer> out;
    for (uint32_t i = 0; i < 64; ++i) {
        v4l2_fmtdesc d{};
        d.index = i;
        d.type = type;
        if (n.ioctl(VIDIOC_ENUM_FMT, &d) < 0)
            break;
        CaptureOffer o;
        o.fourcc = d.pixelformat;
        for (uint32_t k = 0; k < 256; ++k) {
            v4l2_frmsizeenum fs{};
            fs.index = k;
            fs.pixel_format = d.pixelformat;
            if (n.ioctl(VIDIOC_ENUM_FRAMESIZES, &fs) < 0)
                break;
            CaptureOffer::Sizes s;
            if (fs.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
                s.min_w = s.max_w = static_cast<int>(fs.discrete.width);
                s.min_h = s.max_h = static_cast<int>(fs.discrete.height);
            } else {
                s.min_w = static_cast<int>(fs.stepwise.min_width);
                s.max_w = static_cast<int>(fs.stepwise.max_width);
                s.step_w = static_cast<int>(fs.stepwise.step_width);
                s.min_h = static_cast<int>(fs.stepwise.min_height);
                s.max_h = static_cast<int>(fs.stepwise.max_height);
                s.step_h = static_cast<int>(fs.stepwise.step_height);
            }
            o.sizes.push_back(s);
            if (fs.type != V4L2_FRMSIZE_TYPE_DISCRETE)
                break;
        }
        out.push_back(std::move(o));
    }
    return out;
}

std::string first_capture_node() {
    for (const std::string& name : detail::video_node_names()) {
        const std::string path = "/dev/" + name;
        try {
            detail::V4l2Node node(path);
            if (node.is_capture() &&
                !(node.device_caps() & (V4L2_CAP_VIDEO_M2M | V4L2_CAP_VIDEO_M2M_MPLANE)))
                return path;
        } catch (const Error&) {
        }
    }
    return {};
}

}  // namespace

CaptureSource::CaptureSource(const CaptureConfig& config) : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.cfg = config;
    std::string path = config.device.empty() ? first_capture_node() : config.device;
    if (path.empty())
        throw DeviceError("/dev/video*", "no V4L2 capture device", ENODEV);
    if (config.buffers < 1 || config.buffers > 32)
        throw InvalidArgument("camera: buffers must be 1..32");
    m.node = detail::V4l2Node(path);
    if (!m.node.is_capture() || !m.node.has_streaming())
        m.node.fail("VIDIOC_QUERYCAP: not a streaming video capture device", ENODEV);
    m.mplane = m.node.is_capture_mplane();
    m.type = m.mplane ? V4L2_BUF_TYPE_VIDEO_CAPTURE_MPLANE : V4L2_BUF_TYPE_VIDEO_CAPTURE;

    const CaptureChoice choice = choose_capture_format(list_offers(m.node, m.type), config.width,
                                                       config.height, config.fourcc);
    if (!choice.fourcc)
        m.node.fail("VIDIOC_ENUM_FMT: " + choice.why, EINVAL);
    const uint32_t want = choice.fourcc;
    m.note = choice.why;
    v4l2_format f{};
    if (int r = m.try_format(want, f); r < 0)
        m.node.fail("VIDIOC_S_FMT(" + detail::fourcc_str(want) + ")", -r);
    uint32_t w, h, pf;
    if (m.mplane) {
        w = f.fmt.pix_mp.width;
        h = f.fmt.pix_mp.height;
        pf = f.fmt.pix_mp.pixelformat;
        m.num_planes = f.fmt.pix_mp.num_planes;
        m.luma_stride = f.fmt.pix_mp.plane_fmt[0].bytesperline;
        m.luma_size = f.fmt.pix_mp.plane_fmt[0].sizeimage;
    } else {
        w = f.fmt.pix.width;
        h = f.fmt.pix.height;
        pf = f.fmt.pix.pixelformat;
        m.luma_stride = f.fmt.pix.bytesperline;
        m.luma_size = f.fmt.pix.sizeimage;
    }
    if (w != static_cast<uint32_t>(config.width) || h != static_cast<uint32_t>(config.height) ||
        pf != want)
        throw InvalidArgument(path + ": VIDIOC_S_FMT: asked " + detail::fourcc_str(want) + " " +
                              std::to_string(config.width) + "x" + std::to_string(config.height) +
                              ", the camera set " + detail::fourcc_str(pf) + " " +
                              std::to_string(w) + "x" + std::to_string(h));
    m.fourcc = pf;
    m.jpeg = choice.decoded;
    m.in_place = pf != V4L2_PIX_FMT_YUYV && !m.jpeg;
    if (m.jpeg)
        m.decoder = std::make_unique<JpegGrayDecoder>();
    if (pf == V4L2_PIX_FMT_YUYV && m.luma_stride < 2 * config.width)
        throw InvalidArgument(path + ": YUYV bytesperline " + std::to_string(m.luma_stride) +
                              " cannot hold a line");

    v4l2_requestbuffers rb{};
    rb.count = static_cast<uint32_t>(config.buffers);
    rb.type = m.type;
    rb.memory = V4L2_MEMORY_MMAP;
    m.node.xioctl(VIDIOC_REQBUFS, &rb, "VIDIOC_REQBUFS(CAPTURE, MMAP)");
    if (rb.count == 0)
        m.node.fail("VIDIOC_REQBUFS: no buffers", ENOMEM);
    m.bufs.resize(rb.count);
    for (uint32_t i = 0; i < rb.count; ++i) {
        Impl::Buf& b = m.bufs[i];
        v4l2_exportbuffer e{};
        e.type = m.type;
        e.index = i;
        e.plane = 0;
        e.flags = O_RDWR | O_CLOEXEC;
        const int r = m.exported ? m.node.ioctl(VIDIOC_EXPBUF, &e) : -ENOTTY;
        if (r == 0) {
            b.fd = UniqueFD(e.fd);
            b.map = DmabufMap(b.fd.get(), 0, DmabufMap::kRead);
            continue;
        }
        if ((r != -ENOTTY && r != -EINVAL) || (i > 0 && m.exported))
            m.node.fail("VIDIOC_EXPBUF", -r);
        m.exported = false;
        v4l2_plane pl[VIDEO_MAX_PLANES] = {};
        v4l2_buffer qb{};
        qb.type = m.type;
        qb.memory = V4L2_MEMORY_MMAP;
        qb.index = i;
        if (m.mplane) {
            qb.m.planes = pl;
            qb.length = static_cast<uint32_t>(m.num_planes);
        }
        m.node.xioctl(VIDIOC_QUERYBUF, &qb, "VIDIOC_QUERYBUF");
        const std::size_t len = m.mplane ? pl[0].length : qb.length;
        const off_t off = static_cast<off_t>(m.mplane ? pl[0].m.mem_offset : qb.m.offset);
        void* a = ::mmap(nullptr, len, PROT_READ, MAP_SHARED, m.node.fd(), off);
        if (a == MAP_FAILED)
            m.node.fail("mmap of buffer " + std::to_string(i), errno);
        b.node_map.addr = a;
        b.node_map.len = len;
    }
    if (!m.exported && m.in_place) {
        m.in_place = false;
        m.copy_luma = true;
    }
    if (!m.in_place)
        for (Impl::Buf& b : m.bufs)
            b.luma.resize(config.width, config.height);
    m.held.assign(m.bufs.size(), 0);
    if (m.jpeg)  // the decoded copy is what the accelerator reads
        m.luma_stride = m.bufs[0].luma.view().stride;
    m.description = "camera " + path + " (" + m.node.driver() + ", " + detail::fourcc_str(pf) +
                    " " + std::to_string(w) + "x" + std::to_string(h) + ", stride " +
                    std::to_string(m.luma_stride) +
                    (m.mplane ? ", multi-planar" : ", single-planar") +
                    (m.in_place ? ", zero-copy luma"
                     : m.jpeg   ? ", decoded to gray (libjpeg-turbo)"
                                : ", luma copied") +
                    (m.exported ? "" : ", mapped: the driver exports no dmabuf") + ")";
}

CaptureSource::~CaptureSource() {
    if (impl_ && impl_->streaming) {
        uint32_t t = impl_->type;
        (void)impl_->node.ioctl(VIDIOC_STREAMOFF, &t);
    }
}

void CaptureSource::start() {
    Impl& m = *impl_;
    if (m.streaming)
        return;
    for (std::size_t i = 0; i < m.bufs.size(); ++i) {
        v4l2_plane pl[VIDEO_MAX_PLANES] = {};
        v4l2_buffer b{};
        b.type = m.type;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = static_cast<uint32_t>(i);
        if (m.mplane) {
            b.m.planes = pl;
            b.length = static_cast<uint32_t>(m.num_planes);
        }
        m.node.xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF");
    }
    uint32_t t = m.type;
    m.node.xioctl(VIDIOC_STREAMON, &t, "VIDIOC_STREAMON");
    m.streaming = true;
    std::fill(m.held.begin(), m.held.end(), 0);
}

void CaptureSource::stop() {
    Impl& m = *impl_;
    if (!m.streaming)
        return;
    uint32_t t = m.type;
    m.streaming = false;
    m.node.xioctl(VIDIOC_STREAMOFF, &t, "VIDIOC_STREAMOFF");
}

std::optional<CaptureFrame> CaptureSource::dequeue(int timeout_ms) {
    return impl_->take(timeout_ms, false, nullptr);
}

std::optional<CaptureFrame> CaptureSource::dequeue_newest(int timeout_ms, uint64_t* skipped) {
    return impl_->take(timeout_ms, true, skipped);
}

void CaptureSource::requeue(const CaptureFrame& frame) {
    Impl& m = *impl_;
    if (frame.index < 0 || static_cast<std::size_t>(frame.index) >= m.bufs.size())
        throw InvalidArgument(m.description + ": requeue of buffer " + std::to_string(frame.index) +
                              " that is not this camera's");
    m.bufs[static_cast<std::size_t>(frame.index)].end();
    m.held[static_cast<std::size_t>(frame.index)] = 0;
    m.qbuf(static_cast<uint32_t>(frame.index));
}

void CaptureSource::queue_into(Accelerator& acc, const CaptureFrame& frame, uint64_t cookie) const {
    if (frame.in_place)
        acc.queue(frame.dmabuf, cookie);
    else
        acc.queue(frame.luma, cookie);
}

int CaptureSource::poll_fd() const {
    return impl_->node.fd();
}
uint32_t CaptureSource::fourcc() const {
    return impl_->fourcc;
}
int CaptureSource::width() const {
    return impl_->cfg.width;
}
int CaptureSource::height() const {
    return impl_->cfg.height;
}
std::ptrdiff_t CaptureSource::luma_stride() const {
    return impl_->luma_stride;
}
bool CaptureSource::zero_copy() const {
    return impl_->in_place;
}
int CaptureSource::buffers() const {
    return static_cast<int>(impl_->bufs.size());
}
uint64_t CaptureSource::conversions() const {
    return impl_->conversions;
}
uint64_t CaptureSource::corrupt() const {
    return impl_->corrupt;
}
const char* CaptureSource::corrupt_reason() const {
    return impl_->corrupt_reason;
}
const std::string& CaptureSource::format_note() const {
    return impl_->note;
}
const std::string& CaptureSource::description() const {
    return impl_->description;
}

}  // namespace zt
