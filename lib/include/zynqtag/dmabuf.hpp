// DMABUF allocators and CPU mappings.
//
// An allocator hands out dmabufs sized for frames (stride a multiple of the
// core's 64-bit beat). DrmDumbAllocator goes through libdrm: a DRM dumb
// buffer (vgem, or any KMS node) exported by PRIME. DmaHeapAllocator uses a
// /dev/dma_heap/<name> heap when the kernel has one. Whether the accelerator
// can use a buffer without a copy depends on the buffer (the core needs it
// physically contiguous), not on the allocator: zt::Accelerator says so and
// counts the fallback.
//
// DmabufMap maps a dmabuf for the CPU; every CPU access sits between
// DMA_BUF_IOCTL_SYNC START and END (DmabufAccess does it by scope), which is
// where the exporter does its cache maintenance.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <zynqtag/export.h>
#include <zynqtag/unique_fd.hpp>

namespace zt {

struct ZT_EXPORT DmabufBuffer {
    UniqueFD fd;
    std::size_t size = 0;       // bytes
    int width = 0;              // pixels
    int height = 0;             // lines
    std::ptrdiff_t stride = 0;  // bytes per line
};

class ZT_EXPORT DmabufAllocator {
  public:
    virtual ~DmabufAllocator() = default;
    // A width x height buffer of bytes_per_pixel (1 or 2) with the stride the
    // allocator chose (at least the line, a multiple of 8).
    virtual DmabufBuffer allocate(int width, int height, int bytes_per_pixel) = 0;
    virtual const std::string& name() const = 0;  // "vgem (/dev/dri/card0)", "dma_heap system"
};

// DRM dumb buffers (DRM_IOCTL_MODE_CREATE_DUMB) exported with PRIME.
class ZT_EXPORT DrmDumbAllocator : public DmabufAllocator {
  public:
    // path: a DRM node ("/dev/dri/card0"); empty: the first card whose driver
    // is `driver` (default "vgem"). Throws DeviceError when there is none.
    explicit DrmDumbAllocator(const std::string& path = {}, const std::string& driver = "vgem");
    DmabufBuffer allocate(int width, int height, int bytes_per_pixel) override;
    const std::string& name() const override { return name_; }
    // The first /dev/dri/card* whose DRM driver is `driver`, or "".
    static std::string find(const std::string& driver);

  private:
    UniqueFD fd_;
    std::string path_;
    std::string name_;
};

// A dma-buf heap: /dev/dma_heap/<heap>.
class ZT_EXPORT DmaHeapAllocator : public DmabufAllocator {
  public:
    explicit DmaHeapAllocator(const std::string& heap = "system");
    DmabufBuffer allocate(int width, int height, int bytes_per_pixel) override;
    const std::string& name() const override { return name_; }
    static std::vector<std::string> available();  // heap names present, may be empty

  private:
    UniqueFD fd_;
    std::string path_;
    std::string name_;
};

// A CPU mapping of a whole dmabuf (does not own the fd; the mapping keeps the
// buffer alive until unmapped).
class ZT_EXPORT DmabufMap {
  public:
    enum Access : unsigned { kRead = 1, kWrite = 2, kReadWrite = 3 };

    DmabufMap() = default;
    // size 0: the dmabuf's size (lseek SEEK_END).
    DmabufMap(int fd, std::size_t size, Access access);
    DmabufMap(DmabufMap&& o) noexcept;
    DmabufMap& operator=(DmabufMap&& o) noexcept;
    DmabufMap(const DmabufMap&) = delete;
    DmabufMap& operator=(const DmabufMap&) = delete;
    ~DmabufMap();

    // DMA_BUF_IOCTL_SYNC with SYNC_START / SYNC_END for `access`.
    void begin(Access access) const;
    void end(Access access) const;

    uint8_t* data() const { return static_cast<uint8_t*>(addr_); }
    std::size_t size() const { return size_; }
    int fd() const { return fd_; }
    bool mapped() const { return addr_ != nullptr; }

  private:
    void unmap() noexcept;
    void* addr_ = nullptr;
    std::size_t size_ = 0;
    int fd_ = -1;
};

// begin() on construction, end() on destruction.
class ZT_EXPORT DmabufAccess {
  public:
    DmabufAccess(const DmabufMap& map, DmabufMap::Access access) : map_(map), access_(access) {
        map_.begin(access_);
    }
    ~DmabufAccess();
    DmabufAccess(const DmabufAccess&) = delete;
    DmabufAccess& operator=(const DmabufAccess&) = delete;

  private:
    const DmabufMap& map_;
    DmabufMap::Access access_;
};

// Size of a dmabuf (lseek SEEK_END); throws DeviceError naming fd and errno
// when fd is closed or not seekable.
ZT_EXPORT std::size_t dmabuf_size(int fd);

}  // namespace zt
