// zynqtag.Camera (zt::CameraModel) and zynqtag.Pose (a zt::PoseResult's
// solution, as numpy arrays).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "module.hpp"

namespace zt::py_binding {

namespace {

// A solution of the pose, best or alternative. Only the best carries the
// alternative, the covariance and the iteration count.
struct Pose {
    py::object R, t;
    double error = 0;
    py::object alt = py::none();
    py::object covariance = py::none();
    double ambiguity = 0;
    int iterations = 0;
};

Pose solution(const PoseSolution& s) {
    Pose p;
    p.R = doubles(s.pose.R.data(), {3, 3});
    p.t = doubles(s.pose.t.data(), {3});
    p.error = s.error;
    return p;
}

std::vector<double> coefficients(const py::handle& obj) {
    if (obj.is_none())
        return {};
    if (py::isinstance<py::str>(obj))
        throw py::type_error("Camera: distortion must be a sequence of numbers, got str");
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
    if (!a)
        throw py::type_error("Camera: distortion must be a sequence of numbers, got " +
                             type_name(obj));
    return std::vector<double>(a.data(), a.data() + a.size());
}

CameraModel make_camera(double fx, double fy, double cx, double cy, const py::object& dist,
                        const std::string& model, int width, int height) {
    CameraModel c;
    c.fx = fx, c.fy = fy, c.cx = cx, c.cy = cy;
    c.width = width, c.height = height;
    const std::vector<double> k = coefficients(dist);
    if (model == "plumb_bob") {
        // OpenCV's order; its 5-term vector or the first 4.
        if (k.size() != 0 && k.size() != 4 && k.size() != 5)
            throw py::value_error("Camera: plumb_bob distortion is k1, k2, p1, p2[, k3] (" +
                                  std::to_string(k.size()) + " values given)");
        double* dst[5] = {&c.dist.k1, &c.dist.k2, &c.dist.p1, &c.dist.p2, &c.dist.k3};
        for (std::size_t i = 0; i < k.size(); ++i)
            *dst[i] = k[i];
    } else if (model == "equidistant") {
        if (k.size() != 4)
            throw py::value_error("Camera: equidistant distortion is k1, k2, k3, k4 (" +
                                  std::to_string(k.size()) + " values given)");
        c.dist.model = Distortion::Model::Equidistant;
        c.dist.k1 = k[0], c.dist.k2 = k[1], c.dist.k3 = k[2], c.dist.k4 = k[3];
    } else {
        throw py::value_error("Camera: model must be 'plumb_bob' or 'equidistant', got '" + model +
                              "'");
    }
    if (width < 0 || height < 0)
        throw py::value_error("Camera: width and height must be >= 0 (0: any frame size)");
    c.validate();  // InvalidArgument -> ValueError
    return c;
}

py::tuple distortion_of(const CameraModel& c) {
    if (c.dist.model == Distortion::Model::Equidistant)
        return py::make_tuple(c.dist.k1, c.dist.k2, c.dist.k3, c.dist.k4);
    return py::make_tuple(c.dist.k1, c.dist.k2, c.dist.p1, c.dist.p2, c.dist.k3);
}

}  // namespace

py::object pose_object(const PoseResult& r) {
    Pose p = solution(r.best);
    if (r.alt.valid)
        p.alt = py::cast(solution(r.alt));
    p.covariance = doubles(r.covariance.data(), {6, 6});
    p.ambiguity = r.ambiguity_ratio();
    p.iterations = r.iterations;
    return py::cast(std::move(p));
}

void bind_pose(py::module_& m) {
    py::class_<CameraModel>(m, "Camera", R"(A camera model: pinhole with OpenCV's distortion.

Camera(fx, fy, cx, cy, distortion=None, model="plumb_bob", width=0, height=0)

fx, fy, cx, cy are in pixels, OpenCV's convention (the centre of the
top-left pixel is (0, 0)), so an OpenCV calibration is used as it is.
distortion: plumb_bob k1, k2, p1, p2[, k3] (OpenCV's order), or with
model="equidistant" (cv2.fisheye) k1, k2, k3, k4. width, height: the frame
size the calibration is for (0: any; otherwise detect() refuses other sizes).)")
        .def(py::init(&make_camera), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
             py::arg("distortion") = py::none(), py::arg("model") = "plumb_bob",
             py::arg("width") = 0, py::arg("height") = 0)
        .def_static("parse", &CameraModel::parse, py::arg("spec"),
                    "From zynqtag-detect's --camera text: 'fx,fy,cx,cy[,k1,k2,p1,p2[,k3]]' or "
                    "'equidistant:fx,fy,cx,cy,k1,k2,k3,k4'.")
        .def_static("from_file", &read_opencv_calibration, py::arg("path"),
                    "From an OpenCV calibration file (YAML/XML: camera_matrix, "
                    "distortion_coefficients) or a ROS camera_info YAML.")
        .def_readonly("fx", &CameraModel::fx)
        .def_readonly("fy", &CameraModel::fy)
        .def_readonly("cx", &CameraModel::cx)
        .def_readonly("cy", &CameraModel::cy)
        .def_readonly("width", &CameraModel::width)
        .def_readonly("height", &CameraModel::height)
        .def_property_readonly("model",
                               [](const CameraModel& c) { return Distortion::name(c.dist.model); })
        .def_property_readonly("distortion", &distortion_of)
        .def("__repr__", [](const CameraModel& c) {
            return "zynqtag.Camera(" +
                   std::string(py::repr(py::make_tuple(c.fx, c.fy, c.cx, c.cy))) +
                   ", distortion=" + std::string(py::repr(distortion_of(c))) + ", model='" +
                   Distortion::name(c.dist.model) + "', width=" + std::to_string(c.width) +
                   ", height=" + std::to_string(c.height) + ")";
        });

    py::class_<Pose>(m, "Pose", R"(A tag's pose in the camera frame (apriltag 3's frames).

X_cam = R @ X_tag + t: R (3, 3), t (3,) in metres; the tag frame has its
origin at the tag centre, x right and y down as printed, z into the tag.
error: RMS reprojection error over the four corners, pixels.
alt: the other planar minimum (a Pose) or None; ambiguity: alt.error /
error (infinity without alt; near 1: ambiguous). covariance: 6 x 6 over
(rotation vector, t). iterations: Levenberg-Marquardt steps.)")
        .def_readonly("R", &Pose::R)
        .def_readonly("t", &Pose::t)
        .def_readonly("error", &Pose::error)
        .def_readonly("alt", &Pose::alt)
        .def_readonly("covariance", &Pose::covariance)
        .def_readonly("ambiguity", &Pose::ambiguity)
        .def_readonly("iterations", &Pose::iterations)
        .def("__repr__", [](const Pose& p) {
            const py::object t = p.t.attr("tolist")();
            return "zynqtag.Pose(t=" + std::string(py::repr(t)) +
                   ", error=" + std::string(py::repr(py::float_(p.error))) + ")";
        });
}

}  // namespace zt::py_binding
