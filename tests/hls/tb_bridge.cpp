// C++17 side of the testbench bridge (tb_bridge.hpp).
#include "tb_bridge.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

#include <zynqtag/cpu_planes.hpp>

#if ZT_TB_RENDER
#include "render.hpp"
#endif

void zt_tb_reference(const uint8_t* src, int w, int h, std::ptrdiff_t stride,
                     const zt_blur_coefs& k, std::vector<uint8_t>* blur, std::vector<uint16_t>* mag,
                     std::vector<uint16_t>* theta) {
    zt::PlaneSet ref;
    ref.resize(w, h);
    const zt::GrayView in{src, w, h, stride};
    zt::planes_reference(in, k, ref.out());
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    blur->assign(n, 0);
    mag->assign(n, 0);
    theta->assign(n, 0);
    const std::size_t row = static_cast<std::size_t>(w);
    for (int y = 0; y < h; ++y) {
        const std::size_t at = static_cast<std::size_t>(y) * row;
        std::memcpy(blur->data() + at, ref.blur.view().row(y), row);
        std::memcpy(mag->data() + at, ref.mag.view().row(y), row * 2);
        std::memcpy(theta->data() + at, ref.theta.view().row(y), row * 2);
    }
}

#if ZT_TB_RENDER
std::vector<uint8_t> zt_tb_render(int w, int h, std::vector<int>* ids) {
    zt::render::Scene s;
    s.camera = zt::CameraModel::from_vertical_fov(w, h, 55.0);
    const struct {
        int id;
        double x, y, z, rx, ry, rz, size;
    } place[] = {{5, -0.13, 0.02, 0.62, 0.35, -0.45, 0.1, 0.12},
                 {11, 0.11, 0.05, 0.5, -0.25, 0.5, 0.3, 0.1},
                 {23, 0.0, -0.11, 0.75, 0.6, 0.0, -0.2, 0.09}};
    for (const auto& p : place) {
        zt::render::TagSpec t;
        t.family = "tag36h11";
        t.id = p.id;
        t.size = p.size;
        t.margin = 1.0;
        t.pose.R = zt::render::rotation_from_rvec(p.rx, p.ry, p.rz);
        t.pose.t = {p.x, p.y, p.z};
        s.tags.push_back(t);
        ids->push_back(p.id);
    }
    s.background = 110;
    s.black = 30;
    s.white = 220;
    s.illum_gx = 0.3;
    s.illum_gy = -0.2;
    s.noise_sigma = 2.0;
    s.supersample = 4;
    s.seed = 3;
    const zt::render::Rendered r = zt::render::render(s);
    if (r.image.width() != w || r.image.height() != h)
        throw std::runtime_error("zt_render gave a " + std::to_string(r.image.width()) + "x" +
                                 std::to_string(r.image.height()) + " image, not " +
                                 std::to_string(w) + "x" + std::to_string(h));
    for (const auto& t : r.truth) {
        if (!t.in_image || !t.facing)
            throw std::runtime_error("zt_render: tag " + std::to_string(t.id) +
                                     " is not wholly in the image facing the camera");
    }
    std::vector<uint8_t> px(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
    for (int y = 0; y < h; ++y)
        std::memcpy(px.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(w),
                    r.image.view().row(y), static_cast<std::size_t>(w));
    return px;
}
#endif
