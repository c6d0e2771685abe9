// numpy arrays to libzynqtag's plane views and back, shared by every part of
// the module.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>

#include <zynqtag/image.hpp>

namespace zt::py_binding {

namespace py = pybind11;

// A 2-D numpy array of T read as a plane: a view of the caller's memory when
// its pixels are adjacent in each row (C-contiguous, or a crop of such), else
// one packed copy (transposed, strided or negative-step arrays). `arr` keeps
// the caller's array alive while the view is in use.
template <class T>
struct PlaneInput {
    py::array arr;
    Image<T> copy;
    PlaneView<const T> view;
};

// `what` names the argument in errors ("detect: img"). Anything but a numpy
// array or the wrong dtype is a TypeError, another number of dimensions a
// ValueError; both name what was given.
PlaneInput<uint8_t> gray_input(const py::handle& obj, const std::string& what);
PlaneInput<uint16_t> plane16_input(const py::handle& obj, const std::string& what);

// "(480, 640, 3)", "uint16", "list": what the caller passed, for messages.
std::string shape_of(const py::array& a);
std::string type_name(const py::handle& obj);

// A numpy float64 array of that shape holding a copy of `values` (row-major).
py::array_t<double> doubles(const double* values, std::initializer_list<py::ssize_t> shape);

// A 2-D numpy view of a plane that `owner` keeps alive (no copy).
template <class T>
py::array_t<T> view_array(const PlaneView<const T>& p, const py::object& owner) {
    return py::array_t<T>({static_cast<py::ssize_t>(p.height), static_cast<py::ssize_t>(p.width)},
                          {static_cast<py::ssize_t>(p.stride), static_cast<py::ssize_t>(sizeof(T))},
                          p.data, owner);
}

}  // namespace zt::py_binding
