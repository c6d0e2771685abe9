// libFuzzer target: --camera strings ("fx,fy,cx,cy[,k1,k2,p1,p2[,k3]]")
// through zt::CameraModel::parse. A bad string must end in
// zt::InvalidArgument; an accepted model validates, and projecting and
// unprojecting a point must not crash whatever the coefficients.
#include <cstddef>
#include <cstdint>
#include <string>

#include <zynqtag/camera.hpp>
#include <zynqtag/error.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string spec(reinterpret_cast<const char*>(data), size);
    try {
        const zt::CameraModel cam = zt::CameraModel::parse(spec);
        cam.validate();
        double u = 0, v = 0, x = 0, y = 0;
        cam.project(0.1, -0.2, u, v);
        cam.unproject(u, v, x, y);
        cam.unproject(cam.cx + 100, cam.cy - 50, x, y);
    } catch (const zt::InvalidArgument&) {
    }
    return 0;
}
