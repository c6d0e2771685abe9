// The ground-truth JSON of zynqtag-render (format in render.hpp / docs/render.md).
#include <cstdio>
#include <sstream>

#include "../common/json.hpp"
#include "render.hpp"

namespace zt::render {
namespace {

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

template <std::size_t N>
std::string arr(const std::array<double, N>& a) {
    std::string o = "[";
    for (std::size_t i = 0; i < N; ++i)
        o += (i ? ", " : "") + num(a[i]);
    return o + "]";
}

std::string pts(const std::array<std::array<double, 2>, 4>& p) {
    std::string o = "[";
    for (int i = 0; i < 4; ++i)
        o += (i ? ", " : "") + arr(p[i]);
    return o + "]";
}

std::string pose(const Pose& p) {
    return "{\"R\": " + arr(p.R) + ", \"t\": " + arr(p.t) + "}";
}

}  // namespace

std::string truth_json(const Scene& s, const Rendered& r, const std::string& image_path) {
    std::ostringstream o;
    const CameraModel& c = s.camera;
    o << "{\"image\": \"" << zt::tools::json_escape(image_path) << "\", \"width\": " << c.width
      << ", \"height\": " << c.height << ",\n";
    o << " \"camera\": {\"fx\": " << num(c.fx) << ", \"fy\": " << num(c.fy)
      << ", \"cx\": " << num(c.cx) << ", \"cy\": " << num(c.cy) << ", \"dist\": [" << num(c.dist.k1)
      << ", " << num(c.dist.k2) << ", " << num(c.dist.p1) << ", " << num(c.dist.p2) << ", "
      << num(c.dist.k3) << "], \"pixel_convention\": \"opencv\"},\n";
    o << " \"corner_convention\": \"apriltag3\",\n";
    o << " \"render\": {\"supersample\": " << s.supersample
      << ", \"noise_sigma\": " << num(s.noise_sigma) << ", \"blur_sigma\": " << num(s.blur_sigma)
      << ", \"motion\": [" << num(s.motion_px) << ", " << num(s.motion_deg)
      << "], \"illumination\": [" << num(s.illum_gx) << ", " << num(s.illum_gy)
      << "], \"occluders\": " << s.occluders.size() << ", \"clutter\": " << s.clutter.size()
      << ", \"seed\": " << s.seed << "},\n";
    o << " \"tags\": [";
    for (std::size_t i = 0; i < r.truth.size(); ++i) {
        const TagTruth& t = r.truth[i];
        o << (i ? ",\n  " : "\n  ") << "{\"family\": \"" << zt::tools::json_escape(t.family)
          << "\", \"id\": " << t.id << ", \"size\": " << num(t.size)
          << ", \"corners\": " << pts(t.corners) << ", \"center\": " << arr(t.center)
          << ", \"corners_opencv\": " << pts(t.corners_opencv) << ",\n   \"pose\": " << pose(t.pose)
          << ", \"camera_pose\": " << pose(t.camera_pose)
          << ", \"in_image\": " << (t.in_image ? "true" : "false")
          << ", \"occluded\": " << (t.occluded ? "true" : "false")
          << ", \"facing\": " << (t.facing ? "true" : "false") << "}";
    }
    o << "]}\n";
    return o.str();
}

}  // namespace zt::render
