// The ground-truth JSON of zynqtag-render (format in render.hpp / docs/render.md).
#include <cstdio>
#include <sstream>

#include "../common/json.hpp"
#include "render.hpp"

namespace zt::render {
namespace {

using zt::tools::json_array;
using zt::tools::json_number;

std::string pts(const std::array<std::array<double, 2>, 4>& p) {
    std::string o = "[";
    for (int i = 0; i < 4; ++i)
        o += (i ? ", " : "") + json_array(p[i]);
    return o + "]";
}

std::string pose(const Pose& p) {
    return "{\"R\": " + json_array(p.R) + ", \"t\": " + json_array(p.t) + "}";
}

}  // namespace

std::string truth_json(const Scene& s, const Rendered& r, const std::string& image_path) {
    std::ostringstream o;
    const CameraModel& c = s.camera;
    o << "{\"image\": \"" << zt::tools::json_escape(image_path) << "\", \"width\": " << c.width
      << ", \"height\": " << c.height << ",\n";
    o << " \"camera\": {\"fx\": " << json_number(c.fx) << ", \"fy\": " << json_number(c.fy)
      << ", \"cx\": " << json_number(c.cx) << ", \"cy\": " << json_number(c.cy) << ", \"dist\": ["
      << json_number(c.dist.k1) << ", " << json_number(c.dist.k2) << ", " << json_number(c.dist.p1)
      << ", " << json_number(c.dist.p2) << ", " << json_number(c.dist.k3)
      << "], \"pixel_convention\": \"opencv\"},\n";
    o << " \"corner_convention\": \"apriltag3\",\n";
    o << " \"render\": {\"supersample\": " << s.supersample
      << ", \"noise_sigma\": " << json_number(s.noise_sigma)
      << ", \"blur_sigma\": " << json_number(s.blur_sigma) << ", \"motion\": ["
      << json_number(s.motion_px) << ", " << json_number(s.motion_deg) << "], \"illumination\": ["
      << json_number(s.illum_gx) << ", " << json_number(s.illum_gy)
      << "], \"occluders\": " << s.occluders.size() << ", \"clutter\": " << s.clutter.size()
      << ", \"seed\": " << s.seed << "},\n";
    o << " \"tags\": [";
    for (std::size_t i = 0; i < r.truth.size(); ++i) {
        const TagTruth& t = r.truth[i];
        o << (i ? ",\n  " : "\n  ") << "{\"family\": \"" << zt::tools::json_escape(t.family)
          << "\", \"id\": " << t.id << ", \"size\": " << json_number(t.size)
          << ", \"corners\": " << pts(t.corners) << ", \"center\": " << json_array(t.center)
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
