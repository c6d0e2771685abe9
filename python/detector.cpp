// zynqtag.Detector and zynqtag.Detection: zt::Detector with its parameters
// as keyword arguments, and the pose of each tag when a camera is given.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <climits>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <zynqtag/pixel.h>
#include <zynqtag/detector.hpp>
#include <zynqtag/error.hpp>

#include "arrays.hpp"
#include "module.hpp"

namespace zt::py_binding {

namespace {

// ---- Parameters ---------------------------------------------------------------
//
// Every field of zt::DetectorParams by its name, with the range the library
// accepts (Detector::Impl::checked): checked here first so that the error
// names the keyword and its range (the library's messages are about the C++
// struct). The test test_params_ranges_match_the_library keeps the two in step.

struct Param {
    const char* name;
    double DetectorParams::*real = nullptr;
    int DetectorParams::*integer = nullptr;
    long long DetectorParams::*wide = nullptr;
    bool DetectorParams::*flag = nullptr;
    double lo = 0, hi = 0;  // inclusive; +-infinity: unbounded
};

constexpr double kInf = std::numeric_limits<double>::infinity();

Param real(const char* n, double DetectorParams::*f, double lo, double hi) {
    Param p{n};
    p.real = f, p.lo = lo, p.hi = hi;
    return p;
}
Param integer(const char* n, int DetectorParams::*f, double lo, double hi) {
    Param p{n};
    p.integer = f, p.lo = lo, p.hi = hi;
    return p;
}
Param wide(const char* n, long long DetectorParams::*f, double lo) {
    Param p{n};
    p.wide = f, p.lo = lo, p.hi = kInf;
    return p;
}
Param flag(const char* n, bool DetectorParams::*f) {
    Param p{n};
    p.flag = f;
    return p;
}

const std::vector<Param>& params_table() {
    using P = DetectorParams;
    static const std::vector<Param> t = {
        real("sigma", &P::sigma, 0, 2),
        integer("min_mag", &P::min_mag, 1, ZT_MAG_MAX),
        integer("max_edge_cost", &P::max_edge_cost, 1, 32768),
        integer("edge_weight_scale", &P::edge_weight_scale, 1, 254),
        wide("theta_thresh", &P::theta_thresh, 0),
        wide("mag_thresh", &P::mag_thresh, 0),
        integer("min_cluster_pixels", &P::min_cluster_pixels, 2, INT_MAX),
        real("min_segment_length", &P::min_segment_length, 0, kInf),
        real("chain_radius_frac", &P::chain_radius_frac, 0, kInf),
        real("chain_radius_px", &P::chain_radius_px, 0, kInf),
        real("min_quad_edge", &P::min_quad_edge, 0, kInf),
        real("max_aspect", &P::max_aspect, 1, kInf),
        flag("refine_edges", &P::refine_edges),
        integer("max_hamming", &P::max_hamming, 0, 3),
        real("max_false_accept", &P::max_false_accept, 0, 1),
        real("decode_sharpening", &P::decode_sharpening, 0, 2),
        real("min_margin", &P::min_margin, -kInf, kInf),
        integer("threads", &P::threads, 1, 64),
        integer("decimate", &P::decimate, 1, 4),
        flag("debug", &P::debug),
    };
    return t;
}

// A range's end as Python prints it: "2", "0.5" ("%g" would print 1e+06).
std::string number(double v) {
    if (v == std::floor(v) && std::fabs(v) < 1e15)
        return std::to_string(static_cast<long long>(v));
    return py::repr(py::float_(v));
}

std::string range_of(const Param& p) {
    if (p.flag)
        return "True or False";
    if (std::isinf(p.lo) && std::isinf(p.hi))
        return "any finite number";
    if (std::isinf(p.hi) || (p.integer && p.hi == INT_MAX))
        return ">= " + number(p.lo);
    return number(p.lo) + ".." + number(p.hi);
}

[[noreturn]] void out_of_range(const Param& p, const py::handle& v) {
    throw py::value_error("Detector: " + std::string(p.name) + "=" + std::string(py::repr(v)) +
                          " is out of range: allowed " + range_of(p));
}

void set_param(DetectorParams& dp, const Param& p, const py::handle& v) {
    const std::string name = p.name;
    // bool is an int in Python; True as a sigma or a thread count is a mistake.
    const bool is_bool = PyBool_Check(v.ptr()) || type_name(v) == "bool_";  // numpy.bool_
    if (p.flag) {
        if (!is_bool)
            throw py::type_error("Detector: " + name + " must be True or False, got " +
                                 type_name(v));
        dp.*p.flag = PyObject_IsTrue(v.ptr()) == 1;
        return;
    }
    if (p.real) {
        if (is_bool || !PyNumber_Check(v.ptr()) || PyComplex_Check(v.ptr()))
            throw py::type_error("Detector: " + name + " must be a number, got " + type_name(v));
        const double d = py::cast<double>(py::float_(py::reinterpret_borrow<py::object>(v)));
        if (std::isnan(d) || std::isinf(d) || d < p.lo || d > p.hi)
            out_of_range(p, v);
        dp.*p.real = d;
        return;
    }
    // integers: int or anything with __index__ (numpy integers), not floats
    PyObject* idx = is_bool ? nullptr : PyNumber_Index(v.ptr());
    if (!idx) {
        PyErr_Clear();
        throw py::type_error("Detector: " + name + " must be an int, got " + type_name(v));
    }
    int overflow = 0;
    const long long n = PyLong_AsLongLongAndOverflow(idx, &overflow);
    Py_DECREF(idx);
    if (overflow || static_cast<double>(n) < p.lo || static_cast<double>(n) > p.hi)
        out_of_range(p, v);
    if (p.integer)
        dp.*p.integer = static_cast<int>(n);
    else
        dp.*p.wide = n;
}

py::dict params_dict(const DetectorParams& dp) {
    py::dict d;
    for (const Param& p : params_table()) {
        if (p.real)
            d[p.name] = dp.*p.real;
        else if (p.integer)
            d[p.name] = dp.*p.integer;
        else if (p.wide)
            d[p.name] = dp.*p.wide;
        else
            d[p.name] = dp.*p.flag;
    }
    return d;
}

std::vector<std::string> family_list(const py::handle& obj) {
    if (py::isinstance<py::str>(obj))  // one family
        return {obj.cast<std::string>()};
    if (!py::isinstance<py::sequence>(obj))
        throw py::type_error("Detector: families must be a list of family names, got " +
                             type_name(obj));
    std::vector<std::string> names;
    for (const py::handle f : obj) {
        if (!py::isinstance<py::str>(f))
            throw py::type_error("Detector: a family name must be a str, got " + type_name(f));
        names.push_back(f.cast<std::string>());
    }
    return names;
}

// ---- Tag sizes for the pose ----------------------------------------------------

// tag_size: one size for every tag, or {id: size} / {(family, id): size};
// tags without a size get no pose.
struct TagSizes {
    double all = 0;
    std::map<int, double> by_id;
    std::map<std::pair<std::string, int>, double> by_family_id;

    double of(const Detection& d) const {
        const auto fi = by_family_id.find({d.family, d.id});
        if (fi != by_family_id.end())
            return fi->second;
        const auto i = by_id.find(d.id);
        return i != by_id.end() ? i->second : all;
    }
};

double size_value(const py::handle& v, const std::string& where) {
    if (PyBool_Check(v.ptr()) || !PyNumber_Check(v.ptr()))
        throw py::type_error("detect: " + where + " must be a size in metres, got " + type_name(v));
    const double s = py::cast<double>(py::float_(py::reinterpret_borrow<py::object>(v)));
    if (!(s > 0) || std::isinf(s))
        throw py::value_error("detect: " + where + "=" + std::string(py::repr(v)) +
                              " must be a positive size in metres");
    return s;
}

TagSizes tag_sizes(const py::handle& obj) {
    TagSizes t;
    if (!py::isinstance<py::dict>(obj)) {
        t.all = size_value(obj, "tag_size");
        return t;
    }
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(obj)) {
        const std::string where = "tag_size[" + std::string(py::repr(k)) + "]";
        if (py::isinstance<py::tuple>(k) && py::len(k) == 2 &&
            py::isinstance<py::str>(k[py::int_(0)]) && py::isinstance<py::int_>(k[py::int_(1)]))
            t.by_family_id[{k[py::int_(0)].cast<std::string>(), k[py::int_(1)].cast<int>()}] =
                size_value(v, where);
        else if (py::isinstance<py::int_>(k) && !PyBool_Check(k.ptr()))
            t.by_id[k.cast<int>()] = size_value(v, where);
        else
            throw py::type_error("detect: tag_size keys are ids or (family, id) tuples, got " +
                                 std::string(py::repr(k)));
    }
    return t;
}

// ---- Detection -----------------------------------------------------------------

struct PyDetection {
    std::string family;
    int id = -1;
    int hamming = 0;
    double margin = 0;
    py::object center, corners, homography;
    py::object pose = py::none();
    py::object pose_failure = py::none();
};

// What one tag's pose came to, computed without the GIL.
struct PoseOutcome {
    bool tried = false;
    bool ok = false;
    PoseResult result;
    std::string why;
};

class PyDetector {
  public:
    PyDetector(std::vector<std::string> families, const DetectorParams& p) : det_(families, p) {}

    py::list detect(const py::handle& img, const py::object& camera, const py::object& tag_size,
                    const py::object& planes);

    Detector& det() { return det_; }
    std::mutex& mutex() { return mu_; }

  private:
    Detector det_;
    std::mutex mu_;  // zt::Detector is one thread's; Python threads queue here
};

py::list PyDetector::detect(const py::handle& img, const py::object& camera,
                            const py::object& tag_size, const py::object& planes) {
    const PlaneInput<uint8_t> gray = gray_input(img, "detect: img");
    std::optional<CameraModel> cam;
    TagSizes sizes;
    if (camera.is_none() != tag_size.is_none())
        throw py::value_error("detect: the pose needs both camera= and tag_size=");
    if (!camera.is_none()) {
        if (!py::isinstance<CameraModel>(camera))
            throw py::type_error("detect: camera must be a zynqtag.Camera, got " +
                                 type_name(camera));
        cam = camera.cast<CameraModel>();
        if ((cam->width || cam->height) &&
            (cam->width != gray.view.width || cam->height != gray.view.height))
            throw py::value_error("detect: the camera is calibrated for " +
                                  std::to_string(cam->width) + "x" + std::to_string(cam->height) +
                                  " frames, the image is " + std::to_string(gray.view.width) + "x" +
                                  std::to_string(gray.view.height));
        // as zynqtag-detect: corners are checked against the frame
        cam->width = gray.view.width;
        cam->height = gray.view.height;
        sizes = tag_sizes(tag_size);
    }
    std::optional<PlaneInput<uint8_t>> blur;
    std::optional<PlaneInput<uint16_t>> mag, theta;
    if (!planes.is_none()) {
        if (!py::isinstance<py::sequence>(planes) || py::isinstance<py::str>(planes) ||
            py::len(planes) != 3)
            throw py::type_error(
                "detect: planes must be (blur, magnitude, theta) as zynqtag.planes() returns "
                "them, got " +
                type_name(planes));
        const py::sequence s = py::reinterpret_borrow<py::sequence>(planes);
        if (!s[0].is_none())
            blur = gray_input(s[0], "detect: planes[0] (blur)");
        mag = plane16_input(s[1], "detect: planes[1] (magnitude)");
        theta = plane16_input(s[2], "detect: planes[2] (theta)");
    }

    std::vector<Detection> found;
    std::vector<PoseOutcome> poses;
    {
        py::gil_scoped_release nogil;
        std::lock_guard<std::mutex> lock(mu_);
        if (mag) {
            PlanesIn in;
            if (blur)
                in.blur = blur->view;
            in.mag = mag->view;
            in.theta = theta->view;
            found = det_.detect(gray.view, in);
        } else {
            found = det_.detect(gray.view);
        }
        if (cam) {
            poses.resize(found.size());
            for (std::size_t i = 0; i < found.size(); ++i) {
                PoseOutcome& o = poses[i];
                const double s = sizes.of(found[i]);
                if (!(s > 0)) {
                    o.why = "no size for this id in tag_size";
                    continue;
                }
                std::array<Vec2, 4> c;
                for (int k = 0; k < 4; ++k)
                    c[static_cast<std::size_t>(k)] = {found[i].corners[k][0],
                                                      found[i].corners[k][1]};
                const char* why = nullptr;
                o.ok = try_estimate_tag_pose(c, s, *cam, PoseOptions{}, o.result, &why);
                if (!o.ok)
                    o.why = why ? why : "no pose";
            }
        }
    }

    py::list out;
    for (std::size_t i = 0; i < found.size(); ++i) {
        const Detection& d = found[i];
        PyDetection p;
        p.family = d.family;
        p.id = d.id;
        p.hamming = d.hamming;
        p.margin = d.margin;
        p.center = doubles(d.center, {2});
        p.corners = doubles(&d.corners[0][0], {4, 2});
        p.homography = doubles(d.H, {3, 3});
        if (cam) {
            if (poses[i].ok)
                p.pose = pose_object(poses[i].result);
            else
                p.pose_failure = py::str(poses[i].why);
        }
        out.append(py::cast(std::move(p)));
    }
    return out;
}

py::dict stats_dict(const DetectorStats& s) {
    py::dict stages;
    for (int i = 0; i < DetectorStats::kStages; ++i)
        stages[DetectorStats::kStageNames[i]] = s.stage_ms[i];
    py::dict d;
    d["stage_ms"] = stages;
    d["total_ms"] = s.total_ms;
    d["edges"] = s.edges;
    d["clusters"] = s.clusters;
    d["segments"] = s.segments;
    d["quads"] = s.quads;
    d["decoded"] = s.decoded;
    d["memory_bytes"] = s.memory_bytes;
    return d;
}

}  // namespace

void bind_detector(py::module_& m) {
    std::string params_doc;
    for (const Param& p : params_table())
        params_doc += "    " + std::string(p.name) + ": " + range_of(p) + "\n";

    py::class_<PyDetection>(m, "Detection", R"(One tag found by Detector.detect().

family (str), id, hamming (bits corrected), margin (decision margin, gray
levels), center (2,), corners (4, 2) and homography (3, 3), numpy float64,
in apriltag 3's order and pixel convention: corners counter-clockwise from
the tag's (-1, 1) corner, the centre of the top-left pixel at (0.5, 0.5);
the homography maps the tag's (-1..1) square to the image.
pose: a zynqtag.Pose when detect() had a camera and a size for this tag,
else None, with the reason in pose_failure.)")
        .def_readonly("family", &PyDetection::family)
        .def_readonly("id", &PyDetection::id)
        .def_readonly("hamming", &PyDetection::hamming)
        .def_readonly("margin", &PyDetection::margin)
        .def_readonly("center", &PyDetection::center)
        .def_readonly("corners", &PyDetection::corners)
        .def_readonly("homography", &PyDetection::homography)
        .def_readonly("pose", &PyDetection::pose)
        .def_readonly("pose_failure", &PyDetection::pose_failure)
        .def("__repr__", [](const PyDetection& d) {
            const py::object c = d.center.attr("round")(2).attr("tolist")();
            return "zynqtag.Detection(family='" + d.family + "', id=" + std::to_string(d.id) +
                   ", hamming=" + std::to_string(d.hamming) +
                   ", margin=" + std::string(py::repr(py::float_(d.margin))) +
                   ", center=" + std::string(py::repr(c)) + ")";
        });

    py::class_<PyDetector> cls(m, "Detector",
                               (R"(AprilTag detector (zt::Detector).

Detector(families=["tag36h11"], **params)

families: a list of names (zynqtag.family_names()) or one name. params are
zt::DetectorParams' fields by name (lib/include/zynqtag/detector.hpp says
what each does); a value out of range is a ValueError naming it:
)" + params_doc + R"(
One detector runs one frame at a time; detect() releases the GIL, so
detectors in several threads run in parallel.)")
                                   .c_str());
    // name: (lo, hi), inclusive, inf where unbounded; (False, True) for flags
    py::dict ranges;
    for (const Param& p : params_table()) {
        if (p.flag)
            ranges[p.name] = py::make_tuple(false, true);
        else if (p.real)
            ranges[p.name] = py::make_tuple(p.lo, p.hi);
        else
            ranges[p.name] = py::make_tuple(
                py::int_(static_cast<long long>(p.lo)),
                std::isinf(p.hi) ? py::object(py::float_(p.hi))
                                 : py::object(py::int_(static_cast<long long>(p.hi))));
    }
    cls.attr("ranges") = ranges;
    cls.def(py::init([](const py::object& families, const py::kwargs& kw) {
                DetectorParams dp;
                for (const auto& [k, v] : kw) {
                    const std::string key = py::str(k);
                    const Param* p = nullptr;
                    for (const Param& q : params_table())
                        if (key == q.name)
                            p = &q;
                    if (!p)
                        throw py::type_error("Detector: unknown parameter '" + key + "' (known: " +
                                             std::string(py::str(py::str(", ").attr("join")(
                                                 params_dict(DetectorParams{})))) +
                                             ")");
                    set_param(dp, *p, v);
                }
                return std::make_unique<PyDetector>(family_list(families), dp);
            }),
            py::arg("families") = std::vector<std::string>{"tag36h11"})
        .def("detect", &PyDetector::detect, py::arg("img"), py::kw_only(),
             py::arg("camera") = py::none(), py::arg("tag_size") = py::none(),
             py::arg("planes") = py::none(),
             R"(Detects tags in img, a 2-D numpy uint8 array (gray).

Returns a list of Detection. With camera= (a zynqtag.Camera) and tag_size=
(metres across the border: one size, or {id: size} / {(family, id): size})
each detection has its pose. planes=(blur, magnitude, theta), as
zynqtag.planes() or Accelerator.process() make them, skips the detector's
own planes (blur may be None). img is read in place when its rows are
contiguous, else copied once.)")
        .def_property_readonly("params",
                               [](PyDetector& d) { return params_dict(d.det().params()); })
        .def_property_readonly("families",
                               [](PyDetector& d) {
                                   std::vector<std::string> n;
                                   for (const TagFamily& f : d.det().families())
                                       n.push_back(f.name);
                                   return n;
                               })
        .def_property_readonly(
            "stats",
            [](PyDetector& d) {
                std::lock_guard<std::mutex> lock(d.mutex());
                return stats_dict(d.det().stats());
            },
            "The last frame's statistics: time per stage (ms) and counts.")
        .def(
            "debug_image",
            [](PyDetector& d, const std::string& stage) -> py::object {
                std::lock_guard<std::mutex> lock(d.mutex());
                const GrayView v = d.det().debug_image(stage);
                if (v.empty())
                    return py::none();
                py::array_t<uint8_t> a({v.height, v.width});
                for (int y = 0; y < v.height; ++y)
                    std::copy(v.row(y), v.row(y) + v.width, a.mutable_data(y, 0));
                return std::move(a);
            },
            py::arg("stage"),
            "With debug=True: a copy of a stage's picture of the last frame ('edges', "
            "'clusters', 'segments', 'quads'), or None.");
}

}  // namespace zt::py_binding
