// Internal: what a backend of zt::Accelerator implements, and the slot
// bookkeeping both backends share. A slot is one frame's worth of buffers:
// free -> queued (queue) -> held (dequeued, an Output exists) -> free.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include <zynqtag/accel.hpp>

namespace zt::detail {

// Shared: the Accelerator and every Output it handed out hold a reference.
class Backend : public std::enable_shared_from_this<Backend> {
  public:
    static constexpr int kMaxSlots = 32;
    enum class Slot : uint8_t { Free, Queued, Held };

    explicit Backend(const AccelConfig& cfg) : cfg_(cfg) {}
    virtual ~Backend() = default;
    Backend(const Backend&) = delete;
    Backend& operator=(const Backend&) = delete;

    virtual BackendKind kind() const = 0;
    virtual int poll_fd() const = 0;
    // Synchronous, straight into the caller's planes. The default queues,
    // waits, copies out and releases.
    virtual void process_into(const GrayView& in, const PlanesOut& out);

    void queue(const GrayView& in, uint64_t cookie);
    void queue(const DmabufFrame& in, uint64_t cookie);
    bool dequeue(int timeout_ms, Output& out);
    void release(int slot) noexcept;

    const AccelConfig& config() const { return cfg_; }
    const std::string& description() const { return description_; }
    std::string& description() { return description_; }
    // The device node opened (empty for the CPU) and, for auto, why this
    // backend was chosen over the device (empty when the device was taken).
    std::string& device() { return device_; }
    const std::string& device() const { return device_; }
    std::string& reason() { return reason_; }
    const std::string& reason() const { return reason_; }
    const AccelStats& stats() const { return stats_; }
    int queued() const { return fifo_count_; }
    int free_slots() const;

  protected:
    // Backend parts of queue/dequeue/release for one slot. do_wait returns
    // false on timeout and fills the output of the oldest queued slot.
    virtual void do_queue_memory(int slot, const GrayView& in) = 0;
    virtual void do_queue_dmabuf(int slot, const DmabufFrame& in) = 0;
    virtual bool do_wait(int slot, int timeout_ms, PlanesIn& planes, int fds[3],
                         uint32_t& sequence) = 0;
    virtual void do_release(int slot) noexcept = 0;

    void check_frame(int width, int height, std::ptrdiff_t stride, const char* what) const;
    int timeout(int ms) const { return ms < 0 ? cfg_.timeout_ms : ms; }

    AccelConfig cfg_;
    std::string description_;
    std::string device_, reason_;
    AccelStats stats_;

  private:
    int take_slot();
    void push(int slot, uint64_t cookie);

    std::array<Slot, kMaxSlots> slots_{};
    std::array<uint64_t, kMaxSlots> cookies_{};
    std::array<int, kMaxSlots> fifo_{};  // queued slots, oldest first (ring)
    int fifo_head_ = 0;
    int fifo_count_ = 0;
};

std::unique_ptr<Backend> make_cpu_backend(const AccelConfig& cfg);
// Throws DeviceError when the device cannot be opened or set up.
std::unique_ptr<Backend> make_v4l2_backend(const AccelConfig& cfg, const std::string& path);
// "/dev/videoN" of the first zynqtag m2m node, or "" (reason says why).
std::string find_zynqtag_device(std::string& reason);

}  // namespace zt::detail
