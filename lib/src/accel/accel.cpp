// zt::Accelerator: the facade over the backends, the slot bookkeeping they
// share, and backend selection (auto: the device when present, else CPU).
#include <cstring>
#include <string>

#include <zynqtag/accel.hpp>
#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/error.hpp>

#include "accel/backend.hpp"

namespace zt {

const char* to_string(BackendKind kind) {
    switch (kind) {
        case BackendKind::Auto:
            return "auto";
        case BackendKind::V4l2:
            return "v4l2";
        case BackendKind::Cpu:
            return "cpu";
    }
    return "?";
}

BackendKind backend_from_string(const std::string& name) {
    if (name == "auto")
        return BackendKind::Auto;
    if (name == "v4l2")
        return BackendKind::V4l2;
    if (name == "cpu")
        return BackendKind::Cpu;
    throw InvalidArgument("unknown accelerator backend '" + name + "' (auto, v4l2, cpu)");
}

// ---------------------------------------------------------------- Output

Output::Output(Output&& o) noexcept
    : backend_(o.backend_),
      slot_(o.slot_),
      cookie_(o.cookie_),
      sequence_(o.sequence_),
      planes_(o.planes_) {
    std::memcpy(fds_, o.fds_, sizeof fds_);
    o.backend_ = nullptr;
    o.slot_ = -1;
}

Output& Output::operator=(Output&& o) noexcept {
    if (this != &o) {
        release();
        backend_ = std::move(o.backend_);
        slot_ = o.slot_;
        cookie_ = o.cookie_;
        sequence_ = o.sequence_;
        planes_ = o.planes_;
        std::memcpy(fds_, o.fds_, sizeof fds_);
        o.backend_.reset();
        o.slot_ = -1;
    }
    return *this;
}

Output::~Output() {
    release();
}

void Output::release() {
    if (backend_)
        backend_->release(slot_);
    backend_.reset();
    slot_ = -1;
    planes_ = {};
}

int Output::dmabuf_fd(unsigned plane) const {
    switch (plane) {
        case kPlaneBlur:
            return fds_[0];
        case kPlaneMag:
            return fds_[1];
        case kPlaneTheta:
            return fds_[2];
        default:
            throw InvalidArgument(
                "Output::dmabuf_fd: plane must be one of kPlaneBlur, kPlaneMag, "
                "kPlaneTheta");
    }
}

namespace {
template <class T>
void copy_plane(const PlaneView<const T>& src, const PlaneView<T>& dst) {
    if (dst.empty() || src.empty())
        return;
    const std::size_t line = static_cast<std::size_t>(src.width) * sizeof(T);
    for (int y = 0; y < src.height; ++y)
        std::memcpy(dst.row(y), src.row(y), line);
}
}  // namespace

void Output::copy_to(const PlanesOut& out) const {
    if (!backend_)
        throw InvalidArgument("Output::copy_to: empty output");
    const int w = backend_->config().width;
    const int h = backend_->config().height;
    auto check = [&](int pw, int ph, std::ptrdiff_t stride, std::size_t bpp, const char* name) {
        if (pw != w || ph != h || stride < static_cast<std::ptrdiff_t>(w * bpp) ||
            stride % static_cast<std::ptrdiff_t>(bpp) != 0)
            throw InvalidArgument(std::string("Output::copy_to: ") + name + " plane is " +
                                  std::to_string(pw) + "x" + std::to_string(ph) + " stride " +
                                  std::to_string(stride) + ", frame is " + std::to_string(w) + "x" +
                                  std::to_string(h));
    };
    if (!out.blur.empty()) {
        check(out.blur.width, out.blur.height, out.blur.stride, 1, "blur");
        if (planes_.blur.empty())
            throw InvalidArgument("Output::copy_to: the blur plane was not computed");
    }
    if (!out.mag.empty()) {
        check(out.mag.width, out.mag.height, out.mag.stride, 2, "mag");
        if (planes_.mag.empty())
            throw InvalidArgument("Output::copy_to: the mag plane was not computed");
    }
    if (!out.theta.empty()) {
        check(out.theta.width, out.theta.height, out.theta.stride, 2, "theta");
        if (planes_.theta.empty())
            throw InvalidArgument("Output::copy_to: the theta plane was not computed");
    }
    copy_plane(planes_.blur, out.blur);
    copy_plane(planes_.mag, out.mag);
    copy_plane(planes_.theta, out.theta);
}

namespace detail {

// ---------------------------------------------------------------- Backend

void Backend::check_frame(int width, int height, std::ptrdiff_t stride, const char* what) const {
    if (width != cfg_.width || height != cfg_.height)
        throw InvalidArgument(description_ + ": " + what + " is " + std::to_string(width) + "x" +
                              std::to_string(height) + ", the accelerator was opened for " +
                              std::to_string(cfg_.width) + "x" + std::to_string(cfg_.height));
    if (stride < width)
        throw InvalidArgument(description_ + ": " + what + " stride " + std::to_string(stride) +
                              " is smaller than its width " + std::to_string(width));
}

int Backend::free_slots() const {
    int n = 0;
    for (int i = 0; i < cfg_.in_flight; ++i)
        n += slots_[static_cast<std::size_t>(i)] == Slot::Free;
    return n;
}

int Backend::take_slot() {
    for (int i = 0; i < cfg_.in_flight; ++i)
        if (slots_[static_cast<std::size_t>(i)] == Slot::Free)
            return i;
    throw Error(description_ + ": queue: all " + std::to_string(cfg_.in_flight) +
                " slots are queued or held by Outputs (dequeue and release first)");
}

void Backend::push(int slot, uint64_t cookie) {
    slots_[static_cast<std::size_t>(slot)] = Slot::Queued;
    cookies_[static_cast<std::size_t>(slot)] = cookie;
    fifo_[static_cast<std::size_t>((fifo_head_ + fifo_count_) % kMaxSlots)] = slot;
    ++fifo_count_;
}

void Backend::queue(const GrayView& in, uint64_t cookie) {
    if (in.empty())
        throw InvalidArgument(description_ + ": queue: null frame");
    check_frame(in.width, in.height, in.stride, "frame");
    const int slot = take_slot();
    do_queue_memory(slot, in);
    push(slot, cookie);
}

void Backend::queue(const DmabufFrame& in, uint64_t cookie) {
    if (in.fd < 0)
        throw InvalidArgument(description_ + ": queue: dmabuf fd " + std::to_string(in.fd) +
                              " is not a file descriptor");
    check_frame(in.width, in.height, in.stride, "dmabuf frame");
    const int slot = take_slot();
    do_queue_dmabuf(slot, in);
    push(slot, cookie);
}

bool Backend::dequeue(int timeout_ms, Output& out) {
    if (fifo_count_ == 0)
        return false;
    const int slot = fifo_[static_cast<std::size_t>(fifo_head_)];
    PlanesIn planes{};
    int fds[3] = {-1, -1, -1};
    uint32_t seq = 0;
    bool done;
    try {
        done = do_wait(slot, timeout(timeout_ms), planes, fds, seq);
    } catch (...) {
        // The frame is lost (device error, flagged buffer): its slot is free again.
        fifo_head_ = (fifo_head_ + 1) % kMaxSlots;
        --fifo_count_;
        slots_[static_cast<std::size_t>(slot)] = Slot::Free;
        throw;
    }
    if (!done)
        return false;
    fifo_head_ = (fifo_head_ + 1) % kMaxSlots;
    --fifo_count_;
    slots_[static_cast<std::size_t>(slot)] = Slot::Held;
    ++stats_.frames;
    out.release();
    out.backend_ = shared_from_this();
    out.slot_ = slot;
    out.cookie_ = cookies_[static_cast<std::size_t>(slot)];
    out.sequence_ = seq;
    out.planes_ = planes;
    for (int i = 0; i < 3; ++i)
        out.fds_[i] = fds[i];
    return true;
}

void Backend::release(int slot) noexcept {
    if (slot < 0 || slot >= kMaxSlots || slots_[static_cast<std::size_t>(slot)] != Slot::Held)
        return;
    do_release(slot);
    slots_[static_cast<std::size_t>(slot)] = Slot::Free;
}

void Backend::process_into(const GrayView& in, const PlanesOut& out) {
    check_planes_args(in, out);
    queue(in, 0);
    Output o;
    if (!dequeue(cfg_.timeout_ms, o))
        throw Timeout(description_ + ": no frame within " + std::to_string(cfg_.timeout_ms) +
                      " ms");
    o.copy_to(out);
}

}  // namespace detail

// ---------------------------------------------------------------- Accelerator

Accelerator::Accelerator(std::shared_ptr<detail::Backend> backend) : backend_(std::move(backend)) {}
Accelerator::~Accelerator() = default;

std::unique_ptr<Accelerator> Accelerator::open(const AccelConfig& config) {
    AccelConfig cfg = config;
    // The CPU takes any size within its limits; the FPGA core only frames
    // that fit its line buffers. Beyond them, auto uses the CPU for the frame
    // size (docs/accel.md); v4l2 refuses.
    try {
        check_cpu_frame_size(cfg.width, cfg.height);
    } catch (const InvalidArgument& e) {
        throw InvalidArgument(std::string("accelerator: ") + e.what());
    }
    const bool fits_core = cfg.width <= ZT_MAX_WIDTH && cfg.height <= ZT_MAX_HEIGHT;
    const std::string core_limit = "frame size " + std::to_string(cfg.width) + "x" +
                                   std::to_string(cfg.height) + " is larger than the FPGA core's " +
                                   std::to_string(ZT_MAX_WIDTH) + "x" +
                                   std::to_string(ZT_MAX_HEIGHT);
    if (cfg.backend == BackendKind::V4l2 && !fits_core)
        throw InvalidArgument("accelerator: " + core_limit + " (the cpu backend takes it)");
    if (cfg.in_flight < 1 || cfg.in_flight > detail::Backend::kMaxSlots)
        throw InvalidArgument("accelerator: in_flight " + std::to_string(cfg.in_flight) +
                              " is outside 1.." + std::to_string(detail::Backend::kMaxSlots));
    if (cfg.import_slots < cfg.in_flight)
        cfg.import_slots = cfg.in_flight;
    if (cfg.sigma_centi < 0 || cfg.sigma_centi > ZT_SIGMA_MAX_CENTI)
        throw InvalidArgument("accelerator: sigma " + std::to_string(cfg.sigma_centi) +
                              " (hundredths of a pixel) is outside 0.." +
                              std::to_string(ZT_SIGMA_MAX_CENTI));
    if ((cfg.planes & kPlanesAll) == 0 || (cfg.planes & ~static_cast<unsigned>(kPlanesAll)))
        throw InvalidArgument(
            "accelerator: planes mask " + std::to_string(cfg.planes) +
            " must be a non-empty combination of kPlaneBlur|kPlaneMag|kPlaneTheta");
    if (cfg.in_stride != 0 && cfg.in_stride < cfg.width)
        throw InvalidArgument("accelerator: in_stride " + std::to_string(cfg.in_stride) +
                              " is smaller than the width " + std::to_string(cfg.width));
    if (cfg.timeout_ms <= 0)
        throw InvalidArgument("accelerator: timeout_ms must be positive");

    std::unique_ptr<detail::Backend> b;
    switch (cfg.backend) {
        case BackendKind::Cpu:
            b = detail::make_cpu_backend(cfg);
            break;
        case BackendKind::V4l2: {
            std::string path = cfg.device, reason;
            if (path.empty())
                path = detail::find_zynqtag_device(reason);
            if (path.empty())
                throw DeviceError("/dev/video*", reason, ENODEV);
            b = detail::make_v4l2_backend(cfg, path);
            b->device() = path;
            break;
        }
        case BackendKind::Auto: {
            std::string path, reason;
            if (!fits_core) {
                reason = core_limit;
            } else {
                path = cfg.device;
                if (path.empty())
                    path = detail::find_zynqtag_device(reason);
            }
            if (!path.empty()) {
                try {
                    b = detail::make_v4l2_backend(cfg, path);
                    b->description() = "auto: " + b->description();
                    b->device() = path;
                } catch (const Error& e) {
                    reason = e.what();
                }
            }
            if (!b) {
                b = detail::make_cpu_backend(cfg);
                b->description() = "auto: " + reason + ": using " + b->description();
                b->reason() = reason;
            }
            break;
        }
    }
    return std::unique_ptr<Accelerator>(
        new Accelerator(std::shared_ptr<detail::Backend>(std::move(b))));
}

BackendKind Accelerator::kind() const {
    return backend_->kind();
}
const std::string& Accelerator::description() const {
    return backend_->description();
}
const std::string& Accelerator::device() const {
    return backend_->device();
}
const std::string& Accelerator::reason() const {
    return backend_->reason();
}
const AccelConfig& Accelerator::config() const {
    return backend_->config();
}

void Accelerator::process(const GrayView& in, const PlanesOut& out) {
    if (backend_->queued())
        throw InvalidArgument(description() + ": process() while " +
                              std::to_string(backend_->queued()) +
                              " pipelined frames are queued (dequeue them first)");
    backend_->process_into(in, out);
}

namespace {
Output wait_one(detail::Backend& b) {
    Output o;
    if (!b.dequeue(b.config().timeout_ms, o))
        throw Timeout(b.description() + ": no frame within " +
                      std::to_string(b.config().timeout_ms) + " ms");
    return o;
}
}  // namespace

Output Accelerator::process(const GrayView& in) {
    if (backend_->queued())
        throw InvalidArgument(description() + ": process() while frames are queued");
    backend_->queue(in, 0);
    return wait_one(*backend_);
}

Output Accelerator::process(const DmabufFrame& in) {
    if (backend_->queued())
        throw InvalidArgument(description() + ": process() while frames are queued");
    backend_->queue(in, 0);
    return wait_one(*backend_);
}

void Accelerator::queue(const GrayView& in, uint64_t cookie) {
    backend_->queue(in, cookie);
}
void Accelerator::queue(const DmabufFrame& in, uint64_t cookie) {
    backend_->queue(in, cookie);
}

std::optional<Output> Accelerator::dequeue(int timeout_ms) {
    Output o;
    if (!backend_->dequeue(timeout_ms, o))
        return std::nullopt;
    return o;
}

int Accelerator::poll_fd() const {
    return backend_->poll_fd();
}
int Accelerator::queued() const {
    return backend_->queued();
}
int Accelerator::free_slots() const {
    return backend_->free_slots();
}
AccelStats Accelerator::stats() const {
    return backend_->stats();
}

}  // namespace zt
