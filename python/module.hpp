// The parts of the module, one file each, bound into it by module.cpp.
#pragma once

#include <pybind11/pybind11.h>

#include <zynqtag/camera.hpp>
#include <zynqtag/pose.hpp>

namespace zt::py_binding {

namespace py = pybind11;

void bind_pose(py::module_& m);      // Camera, Pose (pose.cpp)
void bind_detector(py::module_& m);  // Detector, Detection (detector.cpp)
void bind_planes(py::module_& m);    // planes(), Accelerator (planes.cpp)

// A Pose object of a PoseResult (pose.cpp), for the detector's results.
py::object pose_object(const PoseResult& r);

}  // namespace zt::py_binding
