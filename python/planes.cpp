// zynqtag.planes() (the CPU backend, into new numpy arrays) and
// zynqtag.Accelerator (zt::Accelerator: the FPGA core when there is one, its
// planes handed out as views of its own buffers).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <string>

#include <zynqtag/accel.hpp>
#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/error.hpp>

#include "arrays.hpp"
#include "module.hpp"

namespace zt::py_binding {

namespace {

// The library computes straight into the arrays' memory: numpy's packed
// lines are strides the CPU backend takes, so there is nothing to copy.
py::tuple planes(const py::handle& img, double sigma) {
    const PlaneInput<uint8_t> in = gray_input(img, "planes: img");
    const zt_blur_coefs k = blur_coefs_for_sigma(sigma);  // ValueError outside 0..2
    check_cpu_frame_size(in.view.width, in.view.height);
    const py::ssize_t h = in.view.height, w = in.view.width;
    py::array_t<uint8_t> blur({h, w});
    py::array_t<uint16_t> mag({h, w}), theta({h, w});
    const PlanesOut out{{blur.mutable_data(), in.view.width, in.view.height, w},
                        {mag.mutable_data(), in.view.width, in.view.height, 2 * w},
                        {theta.mutable_data(), in.view.width, in.view.height, 2 * w}};
    {
        py::gil_scoped_release nogil;
        CpuPlanes().compute(in.view, k, out);
    }
    return py::make_tuple(blur, mag, theta);
}

// One completed frame of the accelerator. Its three arrays share it as their
// base: the frame's buffers go back to the accelerator when the last of them
// is gone (Output::release), and stay valid until then.
struct Frame {
    Output out;
};

class PyAccelerator {
  public:
    explicit PyAccelerator(const AccelConfig& cfg) : acc_(Accelerator::open(cfg)) {}

    py::tuple process(const py::handle& img) {
        const PlaneInput<uint8_t> in = gray_input(img, "Accelerator.process: img");
        auto frame = std::make_unique<Frame>();
        {
            py::gil_scoped_release nogil;
            std::lock_guard<std::mutex> lock(mu_);
            // The library's message speaks of Outputs; here they are arrays.
            if (acc_->free_slots() == 0)
                throw Error(
                    "Accelerator.process: all " + std::to_string(acc_->config().in_flight) +
                    " frames (in_flight) are held by the arrays of earlier results: copy() "
                    "the planes to keep and drop the arrays, or open it with a larger in_flight");
            frame->out = acc_->process(in.view);  // copies the frame in
        }
        const PlanesIn p = frame->out.planes();
        const py::object owner = py::cast(std::move(frame));
        const auto ro = [](py::array a) {
            // the accelerator's buffers are its output, not the caller's to change
            a.attr("setflags")(py::arg("write") = false);
            return a;
        };
        const auto none_or = [&](bool present, py::array a) -> py::object {
            return present ? py::object(ro(std::move(a))) : py::object(py::none());
        };
        return py::make_tuple(none_or(!p.blur.empty(), view_array(p.blur, owner)),
                              none_or(!p.mag.empty(), view_array(p.mag, owner)),
                              none_or(!p.theta.empty(), view_array(p.theta, owner)));
    }

    Accelerator& acc() { return *acc_; }

  private:
    std::unique_ptr<Accelerator> acc_;
    std::mutex mu_;  // one frame at a time through process()
};

AccelConfig accel_config(int width, int height, double sigma, const std::string& backend,
                         const std::string& device, int in_flight, int timeout_ms) {
    AccelConfig c;
    c.backend = backend_from_string(backend);  // ValueError naming the known ones
    c.device = device;
    c.width = width;
    c.height = height;
    if (!(sigma >= 0 && sigma <= ZT_SIGMA_MAX_CENTI / 100.0))
        throw py::value_error("Accelerator: sigma=" + std::string(py::repr(py::float_(sigma))) +
                              " is out of range: allowed 0..2");
    c.sigma_centi = static_cast<int>(std::lround(sigma * 100));
    c.in_flight = in_flight;
    c.timeout_ms = timeout_ms;
    return c;
}

py::dict accel_stats(const AccelStats& s) {
    py::dict d;
    d["frames"] = s.frames;
    d["copied_inputs"] = s.copied_inputs;
    d["zero_copy_inputs"] = s.zero_copy_inputs;
    d["import_fallbacks"] = s.import_fallbacks;
    d["frame_errors"] = s.frame_errors;
    d["last_fallback"] = s.last_fallback;
    return d;
}

}  // namespace

void bind_planes(py::module_& m) {
    m.def("planes", &planes, py::arg("img"), py::kw_only(), py::arg("sigma") = 0.8,
          R"(The pixel front on the CPU: (blur, magnitude, theta) of img.

img: a 2-D numpy uint8 array. blur: uint8, the blurred image; magnitude:
uint16, Q9.4 gradient magnitude; theta: uint16, gradient direction (65536
= 2 pi). New C-contiguous arrays, computed in place by the library's
optimized CPU backend: bit-exact with the FPGA core and zynqtag-planes
--raw. sigma: the blur in pixels, 0..2.)");

    py::class_<Frame>(m, "_Frame",
                      "An accelerator's frame, kept alive by the arrays that view its buffers.");

    py::class_<PyAccelerator>(m, "Accelerator", R"(The pixel front on the FPGA core or the CPU.

Accelerator(width=640, height=480, sigma=0.8, backend="auto", device="",
            in_flight=2, timeout_ms=2000)

backend "auto" takes the zynqtag V4L2 device when there is one, else the
CPU; kind, device and reason say which and why. process(img) returns
(blur, magnitude, theta) as read-only numpy views of the accelerator's own
buffers (no copy; the mapped dmabufs on the FPGA): the buffers are held
while any of the three arrays lives, and at most in_flight frames can be
held at once (copy() what you keep).)")
        .def(py::init([](int width, int height, double sigma, const std::string& backend,
                         const std::string& device, int in_flight, int timeout_ms) {
                 return std::make_unique<PyAccelerator>(
                     accel_config(width, height, sigma, backend, device, in_flight, timeout_ms));
             }),
             py::arg("width") = 640, py::arg("height") = 480, py::kw_only(), py::arg("sigma") = 0.8,
             py::arg("backend") = "auto", py::arg("device") = "", py::arg("in_flight") = 2,
             py::arg("timeout_ms") = 2000)
        .def("process", &PyAccelerator::process, py::arg("img"),
             "(blur, magnitude, theta) of img (a 2-D uint8 array of the accelerator's size); "
             "the frame is copied into the accelerator's input buffer.")
        .def_property_readonly("kind", [](PyAccelerator& a) { return to_string(a.acc().kind()); })
        .def_property_readonly("device", [](PyAccelerator& a) { return a.acc().device(); })
        .def_property_readonly("reason", [](PyAccelerator& a) { return a.acc().reason(); })
        .def_property_readonly("description",
                               [](PyAccelerator& a) { return a.acc().description(); })
        .def_property_readonly("width", [](PyAccelerator& a) { return a.acc().config().width; })
        .def_property_readonly("height", [](PyAccelerator& a) { return a.acc().config().height; })
        .def_property_readonly(
            "sigma", [](PyAccelerator& a) { return a.acc().config().sigma_centi / 100.0; })
        .def_property_readonly("stats",
                               [](PyAccelerator& a) { return accel_stats(a.acc().stats()); })
        .def("__repr__",
             [](PyAccelerator& a) { return "zynqtag.Accelerator(" + a.acc().description() + ")"; });
}

}  // namespace zt::py_binding
