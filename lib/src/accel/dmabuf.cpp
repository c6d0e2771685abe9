// DMABUF allocators (DRM dumb + PRIME through libdrm, dma-buf heaps) and CPU
// mappings with DMA_BUF_IOCTL_SYNC bracketing.
//
// With libdrm (ZT_HAVE_LIBDRM, the host build) the DRM calls go through it.
// The armhf cross build has no libdrm for the target; there the same ioctls
// are issued directly on the kernel's uapi structs, which is all libdrm's
// drmIoctl/drmPrimeHandleToFD do.
#include <dirent.h>
#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <linux/dma-buf.h>
#include <linux/dma-heap.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#if ZT_HAVE_LIBDRM
#include <xf86drm.h>
#include <xf86drmMode.h>
#else
#include <drm/drm.h>
#include <drm/drm_mode.h>
#endif

#include <zynqtag/regs.h>
#include <zynqtag/dmabuf.hpp>
#include <zynqtag/error.hpp>

namespace zt {

namespace {

int xioctl(int fd, unsigned long req, void* arg) {
    int r;
    do {
        r = ::ioctl(fd, req, arg);
    } while (r < 0 && (errno == EINTR || errno == EAGAIN) && req != DMA_BUF_IOCTL_SYNC);
    return r < 0 ? -errno : 0;
}

int drm_ioctl(int fd, unsigned long req, void* arg) {
#if ZT_HAVE_LIBDRM
    return drmIoctl(fd, req, arg) < 0 ? -errno : 0;
#else
    return xioctl(fd, req, arg);
#endif
}

// The DRM driver name of an open node ("vgem"), or "" when it is not DRM.
std::string drm_driver_name(int fd) {
#if ZT_HAVE_LIBDRM
    drmVersionPtr v = drmGetVersion(fd);
    if (!v)
        return {};
    std::string name(v->name, static_cast<std::size_t>(v->name_len));
    drmFreeVersion(v);
    return name;
#else
    char name[64] = {};
    drm_version v{};
    v.name = name;
    v.name_len = sizeof name - 1;
    if (xioctl(fd, DRM_IOCTL_VERSION, &v) < 0)
        return {};
    return std::string(name, std::min<std::size_t>(v.name_len, sizeof name - 1));
#endif
}

std::ptrdiff_t align_up(std::ptrdiff_t v, std::ptrdiff_t a) {
    return (v + a - 1) / a * a;
}

void check_size(const char* who, int width, int height, int bpp) {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384 || (bpp != 1 && bpp != 2))
        throw InvalidArgument(std::string(who) + ": cannot allocate " + std::to_string(width) +
                              "x" + std::to_string(height) + " with " + std::to_string(bpp) +
                              " byte(s) per pixel");
}

}  // namespace

// ---------------------------------------------------------------- DRM dumb

std::string DrmDumbAllocator::find(const std::string& driver) {
    std::vector<std::string> cards;
    if (DIR* d = ::opendir("/dev/dri")) {
        while (dirent* e = ::readdir(d))
            if (!std::strncmp(e->d_name, "card", 4))
                cards.push_back(std::string("/dev/dri/") + e->d_name);
        ::closedir(d);
    }
    std::sort(cards.begin(), cards.end());
    for (const auto& c : cards) {
        UniqueFD fd(::open(c.c_str(), O_RDWR | O_CLOEXEC));
        if (fd && drm_driver_name(fd.get()) == driver)
            return c;
    }
    return {};
}

DrmDumbAllocator::DrmDumbAllocator(const std::string& path, const std::string& driver) {
    path_ = path.empty() ? find(driver) : path;
    if (path_.empty())
        throw DeviceError("/dev/dri", "no DRM device with driver '" + driver + "'", ENODEV);
    fd_ = UniqueFD(::open(path_.c_str(), O_RDWR | O_CLOEXEC));
    if (!fd_)
        throw DeviceError(path_, "open", errno);
    const std::string drv = drm_driver_name(fd_.get());
    if (drv.empty())
        throw DeviceError(path_, "DRM_IOCTL_VERSION (not a DRM device?)", ENOTTY);
    name_ = drv + " (" + path_ + ")";
}

DmabufBuffer DrmDumbAllocator::allocate(int width, int height, int bytes_per_pixel) {
    check_size(name_.c_str(), width, height, bytes_per_pixel);
    drm_mode_create_dumb c{};
    // Dumb buffers are sized in pixels of bpp bits; ask for a line rounded
    // up to the core's beat so the pitch the driver picks can hold it.
    const auto line = align_up(static_cast<std::ptrdiff_t>(width) * bytes_per_pixel, ZT_HW_ALIGN);
    c.width = static_cast<uint32_t>(line / bytes_per_pixel);
    c.height = static_cast<uint32_t>(height);
    c.bpp = static_cast<uint32_t>(8 * bytes_per_pixel);
    if (int r = drm_ioctl(fd_.get(), DRM_IOCTL_MODE_CREATE_DUMB, &c); r < 0)
        throw DeviceError(path_, "DRM_IOCTL_MODE_CREATE_DUMB", -r);
    int prime = -1;
#if ZT_HAVE_LIBDRM
    const int r =
        drmPrimeHandleToFD(fd_.get(), c.handle, DRM_CLOEXEC | DRM_RDWR, &prime) < 0 ? -errno : 0;
#else
    drm_prime_handle p{};
    p.handle = c.handle;
    p.flags = DRM_CLOEXEC | DRM_RDWR;
    const int r = xioctl(fd_.get(), DRM_IOCTL_PRIME_HANDLE_TO_FD, &p);
    prime = p.fd;
#endif
    // The dmabuf holds its own reference to the object.
    drm_gem_close gc{};
    gc.handle = c.handle;
    drm_ioctl(fd_.get(), DRM_IOCTL_GEM_CLOSE, &gc);
    if (r < 0)
        throw DeviceError(path_, "DRM_IOCTL_PRIME_HANDLE_TO_FD", -r);
    DmabufBuffer b;
    b.fd = UniqueFD(prime);
    b.size = static_cast<std::size_t>(c.size);
    b.width = width;
    b.height = height;
    b.stride = static_cast<std::ptrdiff_t>(c.pitch);
    if (b.stride % ZT_HW_ALIGN != 0 || b.stride < width * bytes_per_pixel)
        throw DeviceError(path_,
                          "DRM_IOCTL_MODE_CREATE_DUMB gave pitch " + std::to_string(c.pitch) +
                              ", not usable (multiple of 8 holding a line needed)",
                          EINVAL);
    return b;
}

// ---------------------------------------------------------------- dma heaps

std::vector<std::string> DmaHeapAllocator::available() {
    std::vector<std::string> heaps;
    if (DIR* d = ::opendir("/dev/dma_heap")) {
        while (dirent* e = ::readdir(d))
            if (e->d_name[0] != '.')
                heaps.emplace_back(e->d_name);
        ::closedir(d);
    }
    std::sort(heaps.begin(), heaps.end());
    return heaps;
}

DmaHeapAllocator::DmaHeapAllocator(const std::string& heap)
    : path_("/dev/dma_heap/" + heap), name_("dma_heap " + heap) {
    fd_ = UniqueFD(::open(path_.c_str(), O_RDWR | O_CLOEXEC));
    if (!fd_)
        throw DeviceError(path_, "open", errno);
}

DmabufBuffer DmaHeapAllocator::allocate(int width, int height, int bytes_per_pixel) {
    check_size(name_.c_str(), width, height, bytes_per_pixel);
    const auto stride = align_up(static_cast<std::ptrdiff_t>(width) * bytes_per_pixel, 64);
    dma_heap_allocation_data a{};
    a.len = static_cast<uint64_t>(stride) * static_cast<uint64_t>(height);
    a.fd_flags = O_RDWR | O_CLOEXEC;
    if (int r = xioctl(fd_.get(), DMA_HEAP_IOCTL_ALLOC, &a); r < 0)
        throw DeviceError(path_, "DMA_HEAP_IOCTL_ALLOC", -r);
    DmabufBuffer b;
    b.fd = UniqueFD(static_cast<int>(a.fd));
    b.size = static_cast<std::size_t>(a.len);
    b.width = width;
    b.height = height;
    b.stride = stride;
    return b;
}

// ---------------------------------------------------------------- mappings

std::size_t dmabuf_size(int fd) {
    const off_t end = ::lseek(fd, 0, SEEK_END);
    if (end < 0)
        throw DeviceError("dmabuf fd " + std::to_string(fd), "lseek(SEEK_END)", errno);
    ::lseek(fd, 0, SEEK_SET);
    return static_cast<std::size_t>(end);
}

DmabufMap::DmabufMap(int fd, std::size_t size, Access access) : fd_(fd) {
    size_ = size ? size : dmabuf_size(fd);
    const int prot = ((access & kRead) ? PROT_READ : 0) | ((access & kWrite) ? PROT_WRITE : 0);
    void* p = ::mmap(nullptr, size_, prot, MAP_SHARED, fd, 0);
    if (p == MAP_FAILED)
        throw DeviceError("dmabuf fd " + std::to_string(fd), "mmap", errno);
    addr_ = p;
}

DmabufMap::DmabufMap(DmabufMap&& o) noexcept : addr_(o.addr_), size_(o.size_), fd_(o.fd_) {
    o.addr_ = nullptr;
    o.size_ = 0;
    o.fd_ = -1;
}

DmabufMap& DmabufMap::operator=(DmabufMap&& o) noexcept {
    if (this != &o) {
        unmap();
        addr_ = o.addr_;
        size_ = o.size_;
        fd_ = o.fd_;
        o.addr_ = nullptr;
        o.size_ = 0;
        o.fd_ = -1;
    }
    return *this;
}

DmabufMap::~DmabufMap() {
    unmap();
}

void DmabufMap::unmap() noexcept {
    if (addr_)
        ::munmap(addr_, size_);
    addr_ = nullptr;
}

namespace {
uint64_t sync_flags(DmabufMap::Access a) {
    uint64_t f = 0;
    if (a & DmabufMap::kRead)
        f |= DMA_BUF_SYNC_READ;
    if (a & DmabufMap::kWrite)
        f |= DMA_BUF_SYNC_WRITE;
    return f;
}
void dma_sync(int fd, uint64_t flags) {
    dma_buf_sync s{};
    s.flags = flags;
    int r;
    do {
        r = ::ioctl(fd, DMA_BUF_IOCTL_SYNC, &s);
    } while (r < 0 && (errno == EINTR || errno == EAGAIN));
    if (r < 0)
        throw DeviceError("dmabuf fd " + std::to_string(fd), "DMA_BUF_IOCTL_SYNC", errno);
}
}  // namespace

void DmabufMap::begin(Access access) const {
    dma_sync(fd_, DMA_BUF_SYNC_START | sync_flags(access));
}

void DmabufMap::end(Access access) const {
    dma_sync(fd_, DMA_BUF_SYNC_END | sync_flags(access));
}

DmabufAccess::~DmabufAccess() {
    try {
        map_.end(access_);
    } catch (const Error&) {
        // END only flushes caches; a failure here (device gone) leaves nothing to undo.
    }
}

}  // namespace zt
