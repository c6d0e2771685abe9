// Pinhole + OpenCV radial-tangential or equidistant distortion (see camera.hpp).
#include "zynqtag/camera.hpp"

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "pose_work.hpp"
#include "zynqtag/error.hpp"

namespace zt {

namespace pose_detail {

bool check_camera(const CameraModel& cam, Failure& why) {
    const Distortion& dist = cam.dist;
    const double v[] = {cam.fx,  cam.fy,  cam.cx,  cam.cy,  dist.k1,
                        dist.k2, dist.p1, dist.p2, dist.k3, dist.k4};
    for (double x : v)
        if (!std::isfinite(x)) {
            why.set("camera model: non-finite intrinsic or distortion value");
            return false;
        }
    if (!(cam.fx > 0) || !(cam.fy > 0)) {
        why.set("camera model: focal lengths must be positive (fx=%f, fy=%f)", cam.fx, cam.fy);
        return false;
    }
    if (cam.width < 0 || cam.height < 0) {
        why.set("camera model: negative image size");
        return false;
    }
    if (dist.model == Distortion::Model::Equidistant && (dist.p1 != 0 || dist.p2 != 0)) {
        why.set("camera model: the equidistant model has no tangential terms");
        return false;
    }
    if (dist.model == Distortion::Model::RadialTangential && dist.k4 != 0) {
        why.set("camera model: k4 is a coefficient of the equidistant model");
        return false;
    }
    return true;
}

}  // namespace pose_detail

void CameraModel::validate() const {
    pose_detail::Failure why;
    if (!pose_detail::check_camera(*this, why))
        throw InvalidArgument(why.text);
}

const char* Distortion::name(Model m) {
    return m == Model::Equidistant ? "equidistant" : "plumb_bob";
}

namespace {

// Equidistant: (xd, yd) = s(r) (x, y), s = theta_d(atan r) / r.
struct Fisheye {
    double s, ds_over_r;  // s(r) and s'(r) / r
};

Fisheye fisheye(const Distortion& d, double r2) {
    const double r = std::sqrt(r2);
    if (r < 1e-8) {  // s = 1 + (k1 - 1/3) r^2 + O(r^4)
        return {1 + (d.k1 - 1.0 / 3) * r2, 2 * (d.k1 - 1.0 / 3)};
    }
    const double th = std::atan(r), t2 = th * th;
    const double poly = 1 + t2 * (d.k1 + t2 * (d.k2 + t2 * (d.k3 + t2 * d.k4)));
    const double thd = th * poly;
    const double dthd = 1 + t2 * (3 * d.k1 + t2 * (5 * d.k2 + t2 * (7 * d.k3 + t2 * 9 * d.k4)));
    const double s = thd / r;
    const double ds = (dthd / (1 + r2) * r - thd) / r2;
    return {s, ds / r};
}

}  // namespace

void CameraModel::distort(double x, double y, double& xd, double& yd) const {
    if (dist.model == Distortion::Model::Equidistant) {
        const Fisheye f = fisheye(dist, x * x + y * y);
        xd = f.s * x;
        yd = f.s * y;
        return;
    }
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (dist.k1 + r2 * (dist.k2 + r2 * dist.k3));
    xd = x * radial + 2 * dist.p1 * x * y + dist.p2 * (r2 + 2 * x * x);
    yd = y * radial + dist.p1 * (r2 + 2 * y * y) + 2 * dist.p2 * x * y;
}

void CameraModel::distort_jacobian(double x, double y, double J[4]) const {
    if (dist.model == Distortion::Model::Equidistant) {
        const Fisheye f = fisheye(dist, x * x + y * y);
        J[0] = f.s + f.ds_over_r * x * x;
        J[1] = f.ds_over_r * x * y;
        J[2] = J[1];
        J[3] = f.s + f.ds_over_r * y * y;
        return;
    }
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (dist.k1 + r2 * (dist.k2 + r2 * dist.k3));
    const double dr = dist.k1 + r2 * (2 * dist.k2 + 3 * dist.k3 * r2);  // d radial / d r2
    J[0] = radial + 2 * x * x * dr + 2 * dist.p1 * y + 6 * dist.p2 * x;
    J[1] = 2 * x * y * dr + 2 * dist.p1 * x + 2 * dist.p2 * y;
    J[2] = 2 * x * y * dr + 2 * dist.p1 * x + 2 * dist.p2 * y;
    J[3] = radial + 2 * y * y * dr + 6 * dist.p1 * y + 2 * dist.p2 * x;
}

void CameraModel::project(double x, double y, double& u, double& v) const {
    double xd = x, yd = y;
    if (dist.any())
        distort(x, y, xd, yd);
    u = fx * xd + cx;
    v = fy * yd + cy;
}

bool CameraModel::unproject(double u, double v, double& x, double& y) const {
    const double xd = (u - cx) / fx;
    const double yd = (v - cy) / fy;
    x = xd;
    y = yd;
    if (!dist.any())
        return true;
    // Newton's method on distort(x, y) = (xd, yd), started at the distorted point.
    for (int it = 0; it < 50; ++it) {
        double fx_, fy_, J[4];
        distort(x, y, fx_, fy_);
        distort_jacobian(x, y, J);
        const double ex = fx_ - xd, ey = fy_ - yd;
        const double a = J[0], b = J[1], c = J[2], d = J[3];
        const double det = a * d - b * c;
        if (!(det > 1e-12))
            return false;  // the distortion folds over here: outside its valid field
        const double sx = (d * ex - b * ey) / det;
        const double sy = (a * ey - c * ex) / det;
        x -= sx;
        y -= sy;
        if (std::abs(sx) + std::abs(sy) < 1e-15 * (1 + std::abs(x) + std::abs(y)))
            return true;
    }
    double ux, uy;
    distort(x, y, ux, uy);
    return std::abs(ux - xd) + std::abs(uy - yd) < 1e-12;
}

CameraModel CameraModel::parse(const std::string& full_spec) {
    const std::string kFisheye = "equidistant:";
    const bool fish = full_spec.rfind(kFisheye, 0) == 0;
    const std::string spec = fish ? full_spec.substr(kFisheye.size()) : full_spec;
    std::vector<double> v;
    std::size_t pos = 0;
    while (pos <= spec.size()) {
        std::size_t end = spec.find(',', pos);
        if (end == std::string::npos)
            end = spec.size();
        const std::string item = spec.substr(pos, end - pos);
        char* stop = nullptr;
        const double x = std::strtod(item.c_str(), &stop);
        if (item.empty() || stop == item.c_str() || *stop != '\0')
            throw InvalidArgument("--camera '" + spec + "': '" + item + "' is not a number");
        v.push_back(x);
        pos = end + 1;
    }
    if (fish) {
        if (v.size() != 8)
            throw InvalidArgument("--camera '" + full_spec +
                                  "': expected equidistant:fx,fy,cx,cy,k1,k2,k3,k4 (8 numbers)");
        CameraModel cam;
        cam.fx = v[0];
        cam.fy = v[1];
        cam.cx = v[2];
        cam.cy = v[3];
        cam.dist.model = Distortion::Model::Equidistant;
        cam.dist.k1 = v[4];
        cam.dist.k2 = v[5];
        cam.dist.k3 = v[6];
        cam.dist.k4 = v[7];
        cam.validate();
        return cam;
    }
    if (v.size() != 4 && v.size() != 8 && v.size() != 9)
        throw InvalidArgument(
            "--camera '" + spec +
            "': expected fx,fy,cx,cy[,k1,k2,p1,p2[,k3]] (4, 8 or 9 numbers), got " +
            std::to_string(v.size()));
    CameraModel cam;
    cam.fx = v[0];
    cam.fy = v[1];
    cam.cx = v[2];
    cam.cy = v[3];
    if (v.size() >= 8) {
        cam.dist.k1 = v[4];
        cam.dist.k2 = v[5];
        cam.dist.p1 = v[6];
        cam.dist.p2 = v[7];
    }
    if (v.size() == 9)
        cam.dist.k3 = v[8];
    cam.validate();
    return cam;
}

CameraModel CameraModel::from_vertical_fov(int width, int height, double vfov_deg) {
    if (width <= 0 || height <= 0 || !(vfov_deg > 0 && vfov_deg < 180))
        throw InvalidArgument("camera from field of view: need a positive size and 0 < fov < 180");
    CameraModel cam;
    const double pi = 3.14159265358979323846;
    cam.fy = 0.5 * height / std::tan(0.5 * vfov_deg * pi / 180.0);
    cam.fx = cam.fy;  // square pixels
    // The optical axis goes through the image centre: between the two middle
    // pixels, at (W-1)/2 in OpenCV's convention.
    cam.cx = 0.5 * (width - 1);
    cam.cy = 0.5 * (height - 1);
    cam.width = width;
    cam.height = height;
    return cam;
}

}  // namespace zt
