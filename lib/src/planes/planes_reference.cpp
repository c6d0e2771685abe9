// The reference CPU backend: docs/pixel-pipeline.md, one pixel at a time, with
// the replicate border written out as clamped coordinates. Slow and obvious;
// the optimized backend and the HLS core are tested against it.
#include <vector>

#include <zynqtag/cpu_planes.hpp>

namespace zt {

void planes_reference(const GrayView& in, const zt_blur_coefs& k, const PlanesOut& out) {
    check_planes_args(in, out);
    check_blur_coefs(k);
    const int w = in.width, h = in.height;
    auto pixel = [&](int x, int y) -> int16_t {
        return zt_blur_pixel(in.at(zt_clamp_coord(x, w), zt_clamp_coord(y, h)));
    };

    // B, the blurred image in Q8.4: a vertical pass, then a horizontal one, in Q8.6.
    std::vector<uint16_t> blurred(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
    auto b_at = [&](int x, int y) -> uint16_t {
        return blurred[static_cast<std::size_t>(zt_clamp_coord(y, h)) *
                           static_cast<std::size_t>(w) +
                       static_cast<std::size_t>(zt_clamp_coord(x, w))];
    };
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            int16_t vertical[ZT_BLUR_TAPS];
            for (int i = 0; i < ZT_BLUR_TAPS; ++i) {
                int16_t column[ZT_BLUR_TAPS];
                for (int j = 0; j < ZT_BLUR_TAPS; ++j)
                    column[j] = pixel(x + i - ZT_BLUR_RADIUS, y + j - ZT_BLUR_RADIUS);
                vertical[i] = zt_blur_tap7(column, &k);
            }
            blurred[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                    static_cast<std::size_t>(x)] = zt_blur_finish(zt_blur_tap7(vertical, &k));
        }
    }

    // Gradient by central differences on B (border replicated), then the planes.
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const int16_t gx = zt_gradient(b_at(x + 1, y), b_at(x - 1, y));
            const int16_t gy = zt_gradient(b_at(x, y + 1), b_at(x, y - 1));
            if (!out.blur.empty())
                out.blur.at(x, y) = zt_blur_to_u8(b_at(x, y));
            if (!out.mag.empty())
                out.mag.at(x, y) = zt_magnitude(gx, gy);
            if (!out.theta.empty())
                out.theta.at(x, y) = zt_theta(gx, gy);
        }
    }
}

}  // namespace zt
