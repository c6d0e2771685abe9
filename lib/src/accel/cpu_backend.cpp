// The CPU backend of zt::Accelerator: zt::CpuPlanes behind the same
// queue/dequeue semantics as the device. Pipelined frames run on one worker
// thread (as the core runs beside the CPU); completions are counted on an
// eventfd (EFD_SEMAPHORE), which is the poll fd. Memory frames are copied at
// queue time, as the V4L2 backend copies them into its OUTPUT buffers, so the
// caller may reuse its frame at once in both. Dmabuf inputs are mapped once
// (cached by inode) and read between DMA_BUF_IOCTL_SYNC START and END.
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/dmabuf.hpp>
#include <zynqtag/error.hpp>
#include <zynqtag/unique_fd.hpp>

#include "accel/backend.hpp"

namespace zt::detail {
namespace {

class CpuBackend final : public Backend {
  public:
    explicit CpuBackend(const AccelConfig& cfg) : Backend(cfg) {
        description_ = "cpu";
        zt_blur_coefs_from_sigma(static_cast<uint32_t>(cfg.sigma_centi), &coefs_);
        event_ = UniqueFD(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK | EFD_SEMAPHORE));
        if (!event_)
            throw DeviceError("cpu backend", "eventfd", errno);
        jobs_.resize(static_cast<std::size_t>(cfg.in_flight));
        for (auto& j : jobs_) {
            j.input.resize(cfg.width, cfg.height);
            j.out.resize(cfg.width, cfg.height);
        }
        maps_.resize(static_cast<std::size_t>(cfg.import_slots));
        // Scratch lines of both CpuPlanes sized now, not on the first frame.
        worker_ = std::thread([this] { run(); });
    }

    ~CpuBackend() override {
        {
            std::lock_guard<std::mutex> lk(mu_);
            stop_ = true;
        }
        cv_.notify_all();
        worker_.join();
    }

    BackendKind kind() const override { return BackendKind::Cpu; }
    int poll_fd() const override { return event_.get(); }

    void process_into(const GrayView& in, const PlanesOut& out) override {
        check_planes_args(in, out);
        check_frame(in.width, in.height, in.stride, "frame");
        caller_.compute(in, coefs_, masked(out));
        ++stats_.frames;
    }

  protected:
    void do_queue_memory(int slot, const GrayView& in) override {
        Job& j = jobs_[static_cast<std::size_t>(slot)];
        const std::size_t line = static_cast<std::size_t>(in.width);
        for (int y = 0; y < in.height; ++y)
            std::memcpy(j.input.view().row(y), in.row(y), line);
        ++stats_.copied_inputs;
        j.map = nullptr;
        j.src = j.input.view();
        submit(slot);
    }

    void do_queue_dmabuf(int slot, const DmabufFrame& in) override {
        struct stat st {};
        if (::fstat(in.fd, &st) < 0)
            throw DeviceError("dmabuf fd " + std::to_string(in.fd), "fstat", errno);
        Mapping& m = mapping_for(in.fd, st);
        const std::size_t need =
            in.offset + static_cast<std::size_t>(in.stride) * static_cast<std::size_t>(in.height);
        if (need > m.map.size())
            throw InvalidArgument(description_ + ": dmabuf fd " + std::to_string(in.fd) +
                                  " holds " + std::to_string(m.map.size()) +
                                  " bytes, the frame needs " + std::to_string(need));
        Job& j = jobs_[static_cast<std::size_t>(slot)];
        j.map = &m.map;
        j.src = GrayView{m.map.data() + in.offset, in.width, in.height, in.stride};
        ++stats_.zero_copy_inputs;
        submit(slot);
    }

    bool do_wait(int slot, int timeout_ms, PlanesIn& planes, int fds[3], uint32_t& seq) override {
        pollfd p{event_.get(), POLLIN, 0};
        int r;
        do {
            r = ::poll(&p, 1, timeout_ms);
        } while (r < 0 && errno == EINTR);
        if (r < 0)
            throw DeviceError("cpu backend", "poll(eventfd)", errno);
        if (r == 0)
            return false;
        uint64_t one;
        if (::read(event_.get(), &one, sizeof one) != static_cast<ssize_t>(sizeof one))
            throw DeviceError("cpu backend", "read(eventfd)", errno);
        // The worker runs jobs in queue order: the completion is this slot's.
        Job& j = jobs_[static_cast<std::size_t>(slot)];
        std::exception_ptr err;
        {
            std::lock_guard<std::mutex> lk(mu_);
            err = std::move(j.error);
            j.error = nullptr;
        }
        if (err)
            std::rethrow_exception(err);
        PlanesIn in = j.out.in();
        planes.blur = (cfg_.planes & kPlaneBlur) ? in.blur : PlaneView<const uint8_t>{};
        planes.mag = (cfg_.planes & kPlaneMag) ? in.mag : ConstPlane16{};
        planes.theta = (cfg_.planes & kPlaneTheta) ? in.theta : ConstPlane16{};
        fds[0] = fds[1] = fds[2] = -1;
        seq = j.sequence;
        return true;
    }

    void do_release(int) noexcept override {}

  private:
    struct Job {
        Image<uint8_t> input;  // copy of a memory frame
        PlaneSet out;
        const DmabufMap* map = nullptr;  // dmabuf input, or null
        GrayView src;
        uint32_t sequence = 0;
        std::exception_ptr error;
    };
    struct Mapping {
        dev_t dev = 0;
        ino_t ino = 0;
        uint64_t last_use = 0;
        int busy = 0;  // queued jobs reading it
        DmabufMap map;
    };

    PlanesOut masked(const PlanesOut& out) const {
        PlanesOut o = out;
        if (!(cfg_.planes & kPlaneBlur))
            o.blur = {};
        if (!(cfg_.planes & kPlaneMag))
            o.mag = {};
        if (!(cfg_.planes & kPlaneTheta))
            o.theta = {};
        return o;
    }

    Mapping& mapping_for(int fd, const struct stat& st) {
        Mapping* victim = nullptr;
        for (auto& m : maps_) {
            if (m.map.mapped() && m.dev == st.st_dev && m.ino == st.st_ino) {
                m.last_use = ++use_clock_;
                return m;
            }
        }
        std::lock_guard<std::mutex> lk(mu_);
        for (auto& m : maps_)
            if (m.busy == 0 && (!victim || !m.map.mapped() ||
                                (victim->map.mapped() && m.last_use < victim->last_use)))
                victim = &m;
        if (!victim)
            throw Error(description_ + ": all " + std::to_string(maps_.size()) +
                        " dmabuf mappings are in use");
        victim->map = DmabufMap(fd, 0, DmabufMap::kRead);
        victim->dev = st.st_dev;
        victim->ino = st.st_ino;
        victim->last_use = ++use_clock_;
        ++stats_.import_cache_misses;
        return *victim;
    }

    void submit(int slot) {
        Job& j = jobs_[static_cast<std::size_t>(slot)];
        j.sequence = sequence_++;
        {
            std::lock_guard<std::mutex> lk(mu_);
            if (j.map)
                for (auto& m : maps_)
                    if (&m.map == j.map)
                        ++m.busy;
            ring_[(ring_head_ + ring_count_) % kMaxSlots] = slot;
            ++ring_count_;
        }
        cv_.notify_one();
    }

    void run() {
        CpuPlanes planes;
        for (;;) {
            int slot;
            {
                std::unique_lock<std::mutex> lk(mu_);
                cv_.wait(lk, [this] { return stop_ || ring_count_ > 0; });
                if (stop_)
                    return;
                slot = ring_[ring_head_];
            }
            Job& j = jobs_[static_cast<std::size_t>(slot)];
            std::exception_ptr err;
            try {
                if (j.map) {
                    DmabufAccess access(*j.map, DmabufMap::kRead);
                    planes.compute(j.src, coefs_, masked(j.out.out()));
                } else {
                    planes.compute(j.src, coefs_, masked(j.out.out()));
                }
            } catch (...) {
                err = std::current_exception();
            }
            {
                std::lock_guard<std::mutex> lk(mu_);
                // Moved, not copied: the worker keeps no reference, so the
                // exception is destroyed by the caller that takes it, never
                // here while the caller may still be reading it.
                j.error = std::move(err);
                if (j.map)
                    for (auto& m : maps_)
                        if (&m.map == j.map)
                            --m.busy;
                ring_head_ = (ring_head_ + 1) % kMaxSlots;
                --ring_count_;
            }
            const uint64_t one = 1;
            // An eventfd write of 1 cannot fail short of overflow (2^64 - 2).
            [[maybe_unused]] ssize_t w = ::write(event_.get(), &one, sizeof one);
        }
    }

    zt_blur_coefs coefs_{};
    UniqueFD event_;
    std::vector<Job> jobs_;
    std::vector<Mapping> maps_;
    uint64_t use_clock_ = 0;
    uint32_t sequence_ = 0;
    CpuPlanes caller_;  // synchronous process_into, on the caller's thread

    std::mutex mu_;  // protects ring_*, stop_, Job::error, Mapping::busy
    std::condition_variable cv_;
    int ring_[kMaxSlots] = {};
    int ring_head_ = 0;
    int ring_count_ = 0;
    bool stop_ = false;
    std::thread worker_;
};

}  // namespace

std::unique_ptr<Backend> make_cpu_backend(const AccelConfig& cfg) {
    return std::make_unique<CpuBackend>(cfg);
}

}  // namespace zt::detail
