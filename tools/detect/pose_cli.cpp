#include "pose_cli.hpp"

#include "bundle_arg.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include <zynqtag/error.hpp>

namespace zt::cli {
namespace {

using tools::Json;
using tools::number;

Json array(const double* v, std::size_t n) {
    Json a = Json::array();
    for (std::size_t i = 0; i < n; ++i)
        a.push_back(number(v[i]));
    return a;
}
template <std::size_t N>
Json array(const std::array<double, N>& v) {
    return array(v.data(), N);
}

Json pose_json(const PoseResult& p) {
    Json o;
    o["R"] = array(p.best.pose.R);
    o["t"] = array(p.best.pose.t);
    o["error"] = number(p.best.error);
    if (p.alt.valid) {
        Json alt;
        alt["R"] = array(p.alt.pose.R);
        alt["t"] = array(p.alt.pose.t);
        alt["error"] = number(p.alt.error);
        o["alt"] = alt;
    } else {
        o["alt"] = nullptr;
    }
    std::array<double, 6> sd;
    for (int k = 0; k < 6; ++k)
        sd[static_cast<std::size_t>(k)] =
            std::sqrt(std::max(0.0, p.covariance[static_cast<std::size_t>(7 * k)]));
    o["std"] = array(sd);
    const CameraInTag c = camera_in_tag(p.best.pose);
    Json cam;
    cam["R"] = array(c.pose.R);
    cam["t"] = array(c.pose.t);
    cam["pitch"] = number(c.pitch_deg);
    cam["roll"] = number(c.roll_deg);
    cam["yaw"] = number(c.yaw_deg);
    o["camera"] = cam;
    return o;
}

double parse_size(const std::string& v) {
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !(d > 0) || !std::isfinite(d))
        throw InvalidArgument("--tag-size: '" + v + "' is not a positive size in metres");
    return d;
}

}  // namespace

void PoseCli::add_options(CLI::App& app) {
    const char* g = "Pose (tag in the camera frame, apriltag 3's convention; docs/pose.md)";
    app.add_option("--tag-size", size_specs_,
                   "tag size in metres across the border; ID=M or FAMILY:ID=M for one id "
                   "(repeatable)")
        ->type_name("M")
        ->group(g);
    app.add_option("--camera", camera_spec_,
                   "intrinsics and distortion fx,fy,cx,cy[,k1,k2,p1,p2[,k3]] (OpenCV's pixel "
                   "convention: the centre of the top-left pixel is (0,0))")
        ->type_name("K")
        ->group(g);
    app.add_option("--calib", calib_path_,
                   "calibration file: OpenCV YAML/XML (camera_matrix, distortion_coefficients) "
                   "or ROS camera_info YAML (plumb_bob or equidistant)")
        ->type_name("FILE")
        ->excludes("--camera")
        ->group(g);
    app.add_option("--bundle", bundle_path_,
                   "tag bundle layout (FAMILY ID SIZE X Y Z [RX RY RZ] per line), or an "
                   "apriltag_ros tags.yaml (FILE:NAME picks one of its bundles; its tags are of "
                   "the first --family): one pose of the bundle from all of its tags seen; "
                   "with --draw, the pose axes are drawn (x red, y green, z blue)")
        ->type_name("FILE")
        ->group(g);
}

void PoseCli::finish(const std::string& family) {
    family_ = family;
    for (const std::string& v : size_specs_) {
        const std::size_t eq = v.find('=');
        if (eq == std::string::npos) {
            default_size_ = parse_size(v);
            continue;
        }
        const std::string key = v.substr(0, eq);
        const double s = parse_size(v.substr(eq + 1));
        const std::size_t colon = key.find(':');
        const std::string id_s = colon == std::string::npos ? key : key.substr(colon + 1);
        char* end = nullptr;
        const long id = std::strtol(id_s.c_str(), &end, 10);
        if (id_s.empty() || *end != '\0' || id < 0)
            throw InvalidArgument("--tag-size: expected M, ID=M or FAMILY:ID=M, got '" + v + "'");
        if (colon == std::string::npos)
            id_size_[static_cast<int>(id)] = s;
        else
            family_id_size_[{key.substr(0, colon), static_cast<int>(id)}] = s;
    }
    if (!camera_spec_.empty())
        try {
            cam_ = CameraModel::parse(camera_spec_);
        } catch (const InvalidArgument& e) {
            throw InvalidArgument(std::string("--camera: ") + e.what());
        }
    if (!camera_spec_.empty()) {
        have_camera_ = true;
    } else if (!calib_path_.empty()) {
        cam_ = read_opencv_calibration(calib_path_);
        have_camera_ = true;
    }
    if (!bundle_path_.empty()) {
        zt::tools::BundleArg b = zt::tools::read_bundle_arg(bundle_path_, family_);
        bundle_ = std::move(b.bundle);
        have_bundle_ = true;
        for (const auto& [id, size] : b.standalone)  // a tags.yaml's standalone sizes, unless given
            id_size_.emplace(id, size);
    }
    const bool sizes = default_size_ > 0 || !id_size_.empty() || !family_id_size_.empty();
    if ((sizes || have_bundle_) && !have_camera_)
        throw InvalidArgument("--tag-size/--bundle need the camera: --camera or --calib");
    if (have_camera_ && !sizes && !have_bundle_)
        throw InvalidArgument("--camera/--calib need --tag-size (or --bundle) for poses");
}

double PoseCli::size_for(const Detection& d) const {
    const auto fi = family_id_size_.find({d.family, d.id});
    if (fi != family_id_size_.end())
        return fi->second;
    const auto ii = id_size_.find(d.id);
    if (ii != id_size_.end())
        return ii->second;
    if (have_bundle_)
        if (const BundleTag* t = bundle_.find(d.family, d.id))
            return t->size;
    return default_size_;
}

void PoseCli::check_frame(int width, int height) const {
    if (have_camera_)
        tools::check_calibration_size(cam_, calib_path_.empty() ? "--camera" : calib_path_, width,
                                      height);
}

CameraModel PoseCli::camera_for(int width, int height) const {
    check_frame(width, height);
    CameraModel c = cam_;
    c.width = width;
    c.height = height;
    return c;
}

bool PoseCli::pose_of(const Detection& d, int width, int height, PoseResult& out,
                      std::string& why) const {
    const double s = size_for(d);
    if (!(s > 0)) {
        why = "no size for this id (--tag-size)";
        return false;
    }
    std::array<Vec2, 4> c;
    for (int k = 0; k < 4; ++k)
        c[static_cast<std::size_t>(k)] = {d.corners[k][0], d.corners[k][1]};
    try {
        out = estimate_tag_pose(c, s, camera_for(width, height));
    } catch (const InvalidArgument& e) {
        why = e.what();
        return false;
    }
    return true;
}

void PoseCli::json(Json& rec, const Detection& d, int width, int height) const {
    if (!have_camera_)
        return;
    PoseResult p;
    std::string why;
    if (!pose_of(d, width, height, p, why)) {
        rec["pose"] = nullptr;
        rec["pose_failure"] = why;
        return;
    }
    rec["pose"] = pose_json(p);
}

std::optional<double> PoseCli::distance(const Detection& d, int width, int height) const {
    if (!have_camera_)
        return std::nullopt;
    PoseResult p;
    std::string why;
    if (!pose_of(d, width, height, p, why))
        return std::nullopt;
    const auto& t = p.best.pose.t;
    return std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
}

void PoseCli::frame_json(Json& rec, const std::vector<Detection>& dets, int width,
                         int height) const {
    if (!have_bundle_)
        return;
    std::vector<BundleObservation> seen;
    for (const auto& d : dets) {
        BundleObservation o;
        o.family = d.family;
        o.id = d.id;
        for (int k = 0; k < 4; ++k)
            o.corners[static_cast<std::size_t>(k)] = {d.corners[k][0], d.corners[k][1]};
        seen.push_back(o);
    }
    int used = 0;
    Json b;
    try {
        const PoseResult p =
            estimate_bundle_pose(bundle_, seen, camera_for(width, height), {}, &used);
        b["tags_used"] = used;
        b["pose"] = pose_json(p);
    } catch (const InvalidArgument& e) {
        b["tags_used"] = used;
        b["pose"] = nullptr;
        b["pose_failure"] = e.what();
    }
    rec["bundle"] = b;
}

std::string PoseCli::text(const Detection& d, int width, int height) const {
    if (!have_camera_)
        return "";
    PoseResult p;
    std::string why;
    if (!pose_of(d, width, height, p, why))
        return "    pose: none (" + why + ")\n";
    const CameraInTag c = camera_in_tag(p.best.pose);
    // the other solution's error with the same precision as the best one's
    char alt[32] = "none";
    if (p.alt.valid)
        std::snprintf(alt, sizeof alt, "%.3f px", p.alt.error);
    char b[256];
    std::snprintf(b, sizeof b,
                  "    pose: t = (%.4f, %.4f, %.4f) m, error %.3f px, alt error %s; camera pitch "
                  "%.2f roll %.2f yaw %.2f deg\n",
                  p.best.pose.t[0], p.best.pose.t[1], p.best.pose.t[2], p.best.error, alt,
                  c.pitch_deg, c.roll_deg, c.yaw_deg);
    return b;
}

void PoseCli::draw(cv::Mat& bgr, const std::vector<Detection>& dets) const {
    if (!have_camera_)
        return;
    const CameraModel cam = camera_for(bgr.cols, bgr.rows);
    const int sh = 4;
    auto axes = [&](const RigidPose& P, double len) {
        auto proj = [&](double x, double y, double z, cv::Point& out) {
            const double X = P.R[0] * x + P.R[1] * y + P.R[2] * z + P.t[0];
            const double Y = P.R[3] * x + P.R[4] * y + P.R[5] * z + P.t[1];
            const double Z = P.R[6] * x + P.R[7] * y + P.R[8] * z + P.t[2];
            if (!(Z > 1e-6))
                return false;
            double u, v;
            cam.project(X / Z, Y / Z, u, v);
            if (!std::isfinite(u) || !std::isfinite(v) || std::abs(u) > 1e5 || std::abs(v) > 1e5)
                return false;
            out = cv::Point(static_cast<int>(u * (1 << sh)), static_cast<int>(v * (1 << sh)));
            return true;
        };
        cv::Point o, e;
        if (!proj(0, 0, 0, o))
            return;
        const cv::Scalar col[3] = {{0, 0, 255}, {0, 255, 0}, {255, 0, 0}};
        for (int k = 0; k < 3; ++k)
            if (proj(k == 0 ? len : 0, k == 1 ? len : 0, k == 2 ? len : 0, e))
                cv::line(bgr, o, e, col[k], 2, cv::LINE_AA, sh);
    };
    std::vector<BundleObservation> seen;
    for (const auto& d : dets) {
        PoseResult p;
        std::string why;
        if (pose_of(d, bgr.cols, bgr.rows, p, why))
            axes(p.best.pose, size_for(d) / 2);
        BundleObservation o;
        o.family = d.family;
        o.id = d.id;
        for (int k = 0; k < 4; ++k)
            o.corners[static_cast<std::size_t>(k)] = {d.corners[k][0], d.corners[k][1]};
        seen.push_back(o);
    }
    if (have_bundle_) {
        try {
            const PoseResult p = estimate_bundle_pose(bundle_, seen, cam);
            double len = 0;
            for (const auto& t : bundle_.tags)
                len = std::max(len, t.size);
            axes(p.best.pose, len);
        } catch (const InvalidArgument&) {
        }
    }
}

}  // namespace zt::cli
