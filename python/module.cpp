// The module `zynqtag`: libzynqtag's detector, pose and planes for Python
// (README's Python section). Errors of the library become Python's own:
// InvalidArgument a ValueError, IoError and DeviceError an OSError (with
// errno), Timeout a TimeoutError, any other zt::Error a RuntimeError.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <zynqtag/error.hpp>
#include <zynqtag/family.hpp>

#include "module.hpp"

namespace py = pybind11;

namespace {

void raise_os_error(const zt::Error& e) {
    if (e.error_code() == 0) {
        PyErr_SetString(PyExc_OSError, e.what());
        return;
    }
    // OSError(errno, message): Python picks the subclass (FileNotFoundError...)
    PyErr_SetObject(PyExc_OSError, py::make_tuple(e.error_code(), e.what()).ptr());
}

}  // namespace

PYBIND11_MODULE(zynqtag, m) {
    m.doc() = R"(AprilTag detection, pose and the FPGA core's planes (libzynqtag).

    import zynqtag
    det = zynqtag.Detector(["tag36h11"])
    for d in det.detect(gray):            # 2-D numpy uint8
        print(d.id, d.center, d.corners)

detect(gray, camera=zynqtag.Camera(fx, fy, cx, cy), tag_size=0.16) adds
each tag's pose (d.pose.R, d.pose.t, d.pose.error). zynqtag.planes(gray)
and zynqtag.Accelerator give the blur, magnitude and theta planes.)";
    m.attr("__version__") = ZT_VERSION;

    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p)
                std::rethrow_exception(p);
        } catch (const zt::InvalidArgument& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const zt::Timeout& e) {
            PyErr_SetString(PyExc_TimeoutError, e.what());
        } catch (const zt::IoError& e) {
            raise_os_error(e);
        } catch (const zt::DeviceError& e) {
            raise_os_error(e);
        } catch (const zt::Error& e) {
            PyErr_SetString(PyExc_RuntimeError, e.what());
        }
    });

    m.def("family_names", &zt::family_names,
          "The tag families a Detector takes (libapriltag's), tag36h11 first.");
    zt::py_binding::bind_pose(m);
    zt::py_binding::bind_detector(m);
    zt::py_binding::bind_planes(m);
}
