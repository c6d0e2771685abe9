// Image and plane views and owning buffers shared by every part of libzynqtag.
// Strides are in bytes everywhere, as in V4L2's bytesperline.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>

#include <zynqtag/export.h>

namespace zt {

// A non-owning view of one plane of W x H pixels of type T.
template <class T>
struct PlaneView {
    T* data = nullptr;
    int width = 0;
    int height = 0;
    std::ptrdiff_t stride = 0;  // bytes from one line to the next

    T* row(int y) const {
        return reinterpret_cast<T*>(
            reinterpret_cast<unsigned char*>(const_cast<std::remove_const_t<T>*>(data)) +
            static_cast<std::ptrdiff_t>(y) * stride);
    }
    T& at(int x, int y) const { return row(y)[x]; }
    bool empty() const { return data == nullptr; }
    operator PlaneView<const T>() const { return {data, width, height, stride}; }
};

using GrayView = PlaneView<const uint8_t>;  // input frames, 8-bit V4L2 GREY
using Plane8 = PlaneView<uint8_t>;
using Plane16 = PlaneView<uint16_t>;
using ConstPlane16 = PlaneView<const uint16_t>;

// Where the pixel front writes its planes. A plane whose data is null is not
// computed (as the core's plane-enable register does).
struct ZT_EXPORT PlanesOut {
    Plane8 blur;    // blurred image, 8 bits
    Plane16 mag;    // gradient magnitude, Q9.4
    Plane16 theta;  // gradient direction, 65536 == 2 pi
};

// What the detector reads.
struct ZT_EXPORT PlanesIn {
    PlaneView<const uint8_t> blur;
    ConstPlane16 mag;
    ConstPlane16 theta;
};

// An owning, 64-byte aligned plane with a stride rounded up to 64 bytes, so
// every line starts on a cache line (and on the core's 8-byte beat).
template <class T>
class Image {
  public:
    static constexpr std::ptrdiff_t kAlign = 64;

    Image() = default;
    Image(int width, int height) { resize(width, height); }

    // Reallocates only when the new size needs more memory than held.
    void resize(int width, int height) {
        const std::ptrdiff_t stride =
            (static_cast<std::ptrdiff_t>(width) * static_cast<std::ptrdiff_t>(sizeof(T)) + kAlign -
             1) /
            kAlign * kAlign;
        const std::size_t bytes =
            static_cast<std::size_t>(stride) * static_cast<std::size_t>(height);
        if (bytes > capacity_) {
            buf_.reset(
                static_cast<unsigned char*>(::operator new[](bytes, std::align_val_t(kAlign))));
            capacity_ = bytes;
        }
        width_ = width;
        height_ = height;
        stride_ = stride;
    }

    int width() const { return width_; }
    int height() const { return height_; }
    std::ptrdiff_t stride() const { return stride_; }
    T* data() { return reinterpret_cast<T*>(buf_.get()); }
    const T* data() const { return reinterpret_cast<const T*>(buf_.get()); }
    std::size_t bytes() const { return static_cast<std::size_t>(stride_) * height_; }

    PlaneView<T> view() { return {data(), width_, height_, stride_}; }
    PlaneView<const T> view() const { return {data(), width_, height_, stride_}; }

  private:
    struct Free {
        void operator()(unsigned char* p) const {
            ::operator delete[](p, std::align_val_t(kAlign));
        }
    };
    std::unique_ptr<unsigned char[], Free> buf_;
    std::size_t capacity_ = 0;
    int width_ = 0;
    int height_ = 0;
    std::ptrdiff_t stride_ = 0;
};

// The three planes of one frame, owned.
struct ZT_EXPORT PlaneSet {
    Image<uint8_t> blur;
    Image<uint16_t> mag;
    Image<uint16_t> theta;

    void resize(int width, int height) {
        blur.resize(width, height);
        mag.resize(width, height);
        theta.resize(width, height);
    }
    PlanesOut out() { return {blur.view(), mag.view(), theta.view()}; }
    PlanesIn in() const { return {blur.view(), mag.view(), theta.view()}; }
};

}  // namespace zt
