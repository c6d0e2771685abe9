// Argument checks and coefficient set-up shared by both CPU implementations.
#include <cmath>
#include <cstdint>
#include <string>

#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/error.hpp>

namespace zt {

zt_blur_coefs blur_coefs_for_sigma(double sigma) {
    if (!(sigma >= 0.0) || sigma > ZT_SIGMA_MAX_CENTI / 100.0)
        throw InvalidArgument("blur sigma " + std::to_string(sigma) + " is outside 0.." +
                              std::to_string(ZT_SIGMA_MAX_CENTI / 100.0));
    zt_blur_coefs k{};
    zt_blur_coefs_from_sigma(static_cast<uint32_t>(std::lround(sigma * 100.0)), &k);
    return k;
}

void check_blur_coefs(const zt_blur_coefs& k) {
    if (!zt_blur_coefs_valid(&k))
        throw InvalidArgument("blur coefficients {" + std::to_string(k.c[0]) + ", " +
                              std::to_string(k.c[1]) + ", " + std::to_string(k.c[2]) + ", " +
                              std::to_string(k.c[3]) +
                              "} are not a valid set (unit gain in Q0.10, centre tap >= " +
                              std::to_string(ZT_COEF_CENTRE_MIN) + ")");
}

namespace {

template <class T>
void check_plane(const char* name, const PlaneView<T>& p, int width, int height) {
    if (p.data == nullptr)
        return;
    if (p.width != width || p.height != height)
        throw InvalidArgument(std::string(name) + " plane is " + std::to_string(p.width) + "x" +
                              std::to_string(p.height) + ", the frame is " + std::to_string(width) +
                              "x" + std::to_string(height));
    if (p.stride < static_cast<std::ptrdiff_t>(sizeof(T)) * width)
        throw InvalidArgument(std::string(name) + " plane stride " + std::to_string(p.stride) +
                              " is smaller than a line of " +
                              std::to_string(sizeof(T) * static_cast<std::size_t>(width)) +
                              " bytes");
    // every line of 16-bit pixels on a 16-bit boundary
    if (p.stride % static_cast<std::ptrdiff_t>(alignof(T)) != 0 ||
        reinterpret_cast<std::uintptr_t>(p.data) % alignof(T) != 0)
        throw InvalidArgument(std::string(name) + " plane: stride " + std::to_string(p.stride) +
                              " or start address not a multiple of its " +
                              std::to_string(sizeof(T)) + "-byte pixels");
}

}  // namespace

void check_cpu_frame_size(int width, int height) {
    const std::string size = std::to_string(width) + "x" + std::to_string(height);
    if (width < ZT_MIN_WIDTH || height < ZT_MIN_HEIGHT)
        throw InvalidArgument("frame size " + size + " is smaller than " +
                              std::to_string(ZT_MIN_WIDTH) + "x" + std::to_string(ZT_MIN_HEIGHT));
    if (width > kCpuMaxSide || height > kCpuMaxSide ||
        static_cast<long long>(width) * height > kCpuMaxPixels)
        throw InvalidArgument("frame size " + size + " is larger than the CPU path's " +
                              std::to_string(kCpuMaxSide) + " per side and " +
                              std::to_string(kCpuMaxPixels) + " pixels");
}

void check_planes_args(const GrayView& in, const PlanesOut& out) {
    if (in.data == nullptr)
        throw InvalidArgument("input frame has no data");
    check_cpu_frame_size(in.width, in.height);
    if (in.stride < in.width)
        throw InvalidArgument("input stride " + std::to_string(in.stride) +
                              " is smaller than the width " + std::to_string(in.width));
    check_plane("blur", out.blur, in.width, in.height);
    check_plane("magnitude", out.mag, in.width, in.height);
    check_plane("theta", out.theta, in.width, in.height);
}

}  // namespace zt
