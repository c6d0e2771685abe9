// The accelerator: frames in, planes out, on the FPGA core (through the
// zynqtag V4L2 mem2mem driver) or on the CPU, behind one interface.
//
//   auto acc = zt::Accelerator::open({});           // backend auto
//   std::printf("%s\n", acc->description().c_str()); // which one it picked, why
//   acc->process(frame, planes.out());               // synchronous
//
// Three ways to use it:
//  - synchronous: process() computes one frame and returns when it is done;
//  - pipelined: queue() up to in_flight frames, dequeue() them in order with
//    a timeout, poll_fd() for an event loop;
//  - zero-copy: a DmabufFrame (a camera's EXPBUF fd, an allocator's buffer)
//    as input, and an Output whose planes are dmabufs the accelerator owns,
//    handed out as fds or as CPU views bracketed by DMA_BUF_IOCTL_SYNC.
// A dmabuf the device cannot use (not physically contiguous, odd layout) is
// copied into the accelerator's own buffer instead; stats() counts it and
// keeps the reason.
//
// Every wait has a timeout (AccelConfig::timeout_ms); after open() the frame
// path makes no heap allocation. Errors are zt::Error exceptions
// (zynqtag/error.hpp) naming device, ioctl and errno.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <zynqtag/export.h>
#include <zynqtag/pixel.h>
#include <zynqtag/image.hpp>

namespace zt {

enum class BackendKind { Auto, V4l2, Cpu };
ZT_EXPORT const char* to_string(BackendKind kind);
// "auto", "v4l2", "cpu"; throws InvalidArgument otherwise.
ZT_EXPORT BackendKind backend_from_string(const std::string& name);

// Which planes to compute (bit mask).
enum PlaneBits : unsigned {
    kPlaneBlur = 1u << 0,
    kPlaneMag = 1u << 1,
    kPlaneTheta = 1u << 2,
    kPlanesGradient = kPlaneMag | kPlaneTheta,
    kPlanesAll = kPlaneBlur | kPlaneMag | kPlaneTheta,
};

struct ZT_EXPORT AccelConfig {
    BackendKind backend = BackendKind::Auto;
    // V4L2: "/dev/videoN"; empty: the first video node whose driver is
    // "zynqtag" (sysfs name, confirmed by VIDIOC_QUERYCAP).
    std::string device;
    int width = 640;  // frame size, fixed for the accelerator's life
    int height = 480;
    // Bytes per line of input frames (0: the device's natural stride). A
    // dmabuf input must have exactly this stride.
    std::ptrdiff_t in_stride = 0;
    int sigma_centi = ZT_SIGMA_DEFAULT_CENTI;  // blur sigma, hundredths of a pixel
    unsigned planes = kPlanesAll;              // PlaneBits
    int in_flight = 2;                         // pipelined frames (slots), >= 1
    // V4L2: buffer indices kept for imported dmabufs, so a camera's buffers
    // keep their index and the kernel does not remap them. >= in_flight.
    int import_slots = 8;
    int timeout_ms = 2000;  // every wait on the device or the worker
    // V4L2: CPU-cached output planes (V4L2_MEMORY_FLAG_NON_COHERENT, synced
    // by vb2 at each dequeue) when the driver allows cache hints (kernel
    // 6.1+); false: uncached, write-combined planes.
    bool cached_planes = true;
};

// A frame held in a dmabuf. The fd is not owned; it must stay open until the
// frame has been dequeued.
struct ZT_EXPORT DmabufFrame {
    int fd = -1;
    std::size_t offset = 0;     // of the first pixel
    std::ptrdiff_t stride = 0;  // bytes per line
    int width = 0;
    int height = 0;
};

struct ZT_EXPORT AccelStats {
    uint64_t frames = 0;            // completed frames
    uint64_t copied_inputs = 0;     // memory frames copied into the accelerator's buffers
    uint64_t zero_copy_inputs = 0;  // dmabufs used by the device (or CPU) in place
    uint64_t import_fallbacks = 0;  // dmabufs the device refused, copied instead
    // Dmabufs met for the first time (or again after eviction): the V4L2
    // backend binds them to a new OUTPUT index (the kernel maps them), the
    // CPU backend maps them. A camera with B buffers costs B misses, then none.
    uint64_t import_cache_misses = 0;
    uint64_t frame_errors = 0;  // frames the device returned as failed
    std::string last_fallback;  // why the last fallback happened
};

namespace detail {
class Backend;
}

// A completed frame. Move-only; its buffers return to the accelerator when it
// is destroyed or release()d. Its plane views and fds are valid until then,
// even if the Accelerator itself is destroyed first (the Output keeps the
// backend alive).
class ZT_EXPORT Output {
  public:
    Output() = default;
    Output(Output&& o) noexcept;
    Output& operator=(Output&& o) noexcept;
    Output(const Output&) = delete;
    Output& operator=(const Output&) = delete;
    ~Output();

    // CPU views of the computed planes (the others are empty). V4L2: mapped
    // dmabufs, between DMA_BUF_IOCTL_SYNC START and END until release.
    const PlanesIn& planes() const { return planes_; }
    // The dmabuf fd of one plane (kPlaneBlur, kPlaneMag or kPlaneTheta),
    // owned by the accelerator: dup() it to keep it. -1 on the CPU backend.
    int dmabuf_fd(unsigned plane) const;
    uint64_t cookie() const { return cookie_; }      // as given to queue()
    uint32_t sequence() const { return sequence_; }  // device's sequence number
    bool valid() const { return backend_ != nullptr; }
    // Copies the planes into out (non-empty planes of out only).
    void copy_to(const PlanesOut& out) const;
    void release();

  private:
    friend class detail::Backend;
    std::shared_ptr<detail::Backend> backend_;
    int slot_ = -1;
    uint64_t cookie_ = 0;
    uint32_t sequence_ = 0;
    PlanesIn planes_;
    int fds_[3] = {-1, -1, -1};
};

class ZT_EXPORT Accelerator {
  public:
    // Opens the backend the config asks for. Auto takes the zynqtag device
    // when it is there and opens, else the CPU; description() says which and
    // why. An explicit V4l2 backend that fails throws.
    static std::unique_ptr<Accelerator> open(const AccelConfig& config);
    ~Accelerator();
    Accelerator(const Accelerator&) = delete;
    Accelerator& operator=(const Accelerator&) = delete;

    BackendKind kind() const;
    // "v4l2 /dev/video0 (zynqtag, platform:43c00000.zynqtag)" or "cpu", and
    // for auto the reason ("auto: no zynqtag video device: using cpu").
    const std::string& description() const;
    // The same as fields: the device node opened ("" for the CPU), and for
    // auto on the CPU why the device was not used ("" otherwise).
    const std::string& device() const;
    const std::string& reason() const;
    const AccelConfig& config() const;

    // Synchronous: one frame, planes back.
    void process(const GrayView& in, const PlanesOut& out);  // copies in and out
    Output process(const GrayView& in);                      // copies in
    Output process(const DmabufFrame& in);                   // zero-copy when possible

    // Pipelined. queue() takes a free slot (throws zt::Error when all
    // in_flight slots are queued or held by Outputs); a memory frame is copied
    // before queue() returns, a dmabuf must stay valid until dequeued.
    void queue(const GrayView& in, uint64_t cookie);
    void queue(const DmabufFrame& in, uint64_t cookie);
    // The oldest queued frame, waiting at most timeout_ms (0: do not wait;
    // <0: the config's timeout). nullopt when it is not done in time or none
    // is queued. A frame the device failed throws DeviceError.
    std::optional<Output> dequeue(int timeout_ms);
    // Readable (POLLIN) when dequeue(0) may return a frame: an eventfd (CPU)
    // or the video fd (V4L2; an epoll fd over both contexts when blur and
    // gradient planes are both computed). Wake-ups can be spurious. Poll it
    // while frames are queued: with nothing queued a V4L2 m2m node reports
    // POLLERR (the kernel's rule for idle m2m queues).
    int poll_fd() const;
    int queued() const;      // frames queued, not yet dequeued
    int free_slots() const;  // slots neither queued nor held by an Output

    AccelStats stats() const;

  private:
    // Only open() makes one (ZT_LOCAL: its signature names a library internal).
    ZT_LOCAL explicit Accelerator(std::shared_ptr<detail::Backend> backend);
    std::shared_ptr<detail::Backend> backend_;
};

}  // namespace zt
