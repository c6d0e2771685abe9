// zt::CaptureSource: a V4L2 capture node streaming MMAP buffers exported as dmabufs.
#include <zynqtag/camera_source.hpp>

#include <fcntl.h>
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

#include <zynqtag/dmabuf.hpp>
#include <zynqtag/error.hpp>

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
    bool streaming = false;
    uint64_t conversions = 0;

    struct Buf {
        UniqueFD fd;  // exported plane 0 (the luma)
        DmabufMap map;
        Image<uint8_t> luma;  // YUYV: extracted luma
    };
    std::vector<Buf> bufs;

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

bool offers(const detail::V4l2Node& n, uint32_t type, uint32_t fourcc) {
    for (uint32_t i = 0;; ++i) {
        v4l2_fmtdesc d{};
        d.index = i;
        d.type = type;
        if (n.ioctl(VIDIOC_ENUM_FMT, &d) < 0)
            return false;
        if (d.pixelformat == fourcc)
            return true;
    }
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

    const uint32_t prefs[] = {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_NV12, V4L2_PIX_FMT_NV12M,
                              V4L2_PIX_FMT_YUYV};
    uint32_t want = config.fourcc;
    if (!want) {
        for (uint32_t f : prefs)
            if (offers(m.node, m.type, f)) {
                want = f;
                break;
            }
    }
    if (!want || !offers(m.node, m.type, want))
        m.node.fail("VIDIOC_ENUM_FMT: none of GREY, NV12, NV12M, YUYV" +
                        (config.fourcc ? " (asked " + detail::fourcc_str(config.fourcc) + ")"
                                       : std::string()),
                    EINVAL);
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
    m.in_place = pf != V4L2_PIX_FMT_YUYV;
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
        m.node.xioctl(VIDIOC_EXPBUF, &e, "VIDIOC_EXPBUF");
        b.fd = UniqueFD(e.fd);
        b.map = DmabufMap(b.fd.get(), 0, DmabufMap::kRead);
        if (!m.in_place)
            b.luma.resize(config.width, config.height);
    }
    m.description = "camera " + path + " (" + m.node.driver() + ", " + detail::fourcc_str(pf) +
                    " " + std::to_string(w) + "x" + std::to_string(h) + ", stride " +
                    std::to_string(m.luma_stride) +
                    (m.mplane ? ", multi-planar" : ", single-planar") +
                    (m.in_place ? ", zero-copy luma" : ", luma copied") + ")";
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
    Impl& m = *impl_;
    if (!m.streaming)
        throw InvalidArgument(m.description + ": dequeue before start()");
    const int t = timeout_ms < 0 ? m.cfg.timeout_ms : timeout_ms;
    v4l2_plane pl[VIDEO_MAX_PLANES] = {};
    v4l2_buffer b{};
    b.type = m.type;
    b.memory = V4L2_MEMORY_MMAP;
    if (m.mplane) {
        b.m.planes = pl;
        b.length = static_cast<uint32_t>(m.num_planes);
    }
    int r = m.node.ioctl(VIDIOC_DQBUF, &b);
    if (r == -EAGAIN) {
        const short rev = m.node.wait(POLLIN, t);
        if (rev == 0)
            return std::nullopt;
        r = m.node.ioctl(VIDIOC_DQBUF, &b);
        if (r == -EAGAIN)
            return std::nullopt;
    }
    if (r < 0)
        m.node.fail("VIDIOC_DQBUF", -r);
    if (b.index >= m.bufs.size())
        m.node.fail("VIDIOC_DQBUF: buffer index " + std::to_string(b.index) + " out of range", EIO);
    Impl::Buf& buf = m.bufs[b.index];
    CaptureFrame f;
    f.index = static_cast<int>(b.index);
    f.sequence = b.sequence;
    f.timestamp_us = static_cast<uint64_t>(b.timestamp.tv_sec) * 1000000u +
                     static_cast<uint64_t>(b.timestamp.tv_usec);
    f.monotonic = (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    f.in_place = m.in_place;
    f.dmabuf = DmabufFrame{buf.fd.get(), 0, m.luma_stride, m.cfg.width, m.cfg.height};
    buf.map.begin(DmabufMap::kRead);
    if (m.in_place) {
        f.luma = GrayView{buf.map.data(), m.cfg.width, m.cfg.height, m.luma_stride};
    } else {
        // YUYV: Y0 U Y1 V, luma every other byte.
        auto dst = buf.luma.view();
        for (int y = 0; y < m.cfg.height; ++y) {
            const uint8_t* s = buf.map.data() + static_cast<std::ptrdiff_t>(y) * m.luma_stride;
            uint8_t* d = dst.row(y);
            for (int x = 0; x < m.cfg.width; ++x)
                d[x] = s[2 * x];
        }
        ++m.conversions;
        f.luma = buf.luma.view();
    }
    return f;
}

void CaptureSource::requeue(const CaptureFrame& frame) {
    Impl& m = *impl_;
    if (frame.index < 0 || static_cast<std::size_t>(frame.index) >= m.bufs.size())
        throw InvalidArgument(m.description + ": requeue of buffer " + std::to_string(frame.index) +
                              " that is not this camera's");
    m.bufs[static_cast<std::size_t>(frame.index)].map.end(DmabufMap::kRead);
    v4l2_plane pl[VIDEO_MAX_PLANES] = {};
    v4l2_buffer b{};
    b.type = m.type;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = static_cast<uint32_t>(frame.index);
    if (m.mplane) {
        b.m.planes = pl;
        b.length = static_cast<uint32_t>(m.num_planes);
    }
    m.node.xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF");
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
const std::string& CaptureSource::description() const {
    return impl_->description;
}

}  // namespace zt
