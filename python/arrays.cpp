#include "arrays.hpp"

#include <cstring>

namespace zt::py_binding {

std::string shape_of(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i)
        s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string type_name(const py::handle& obj) {
    return py::str(py::type::handle_of(obj).attr("__name__"));
}

namespace {

template <class T>
PlaneInput<T> plane_input(const py::handle& obj, const std::string& what, const char* dtype) {
    const std::string want = what + " must be a 2-D numpy " + dtype + " array";
    if (!py::isinstance<py::array>(obj))
        throw py::type_error(want + ", got " + type_name(obj));
    PlaneInput<T> in;
    in.arr = py::reinterpret_borrow<py::array>(obj);
    const py::dtype dt = in.arr.dtype();
    // kind, size and byte order rather than one dtype object: numpy's bool is
    // 1 byte too, and '<u2' is uint16 here but '>u2' is not.
    if (dt.kind() != 'u' || dt.itemsize() != static_cast<py::ssize_t>(sizeof(T)) ||
        !dt.attr("isnative").cast<bool>())
        throw py::type_error(want + ", got dtype " + std::string(py::str(py::handle(dt))));
    if (in.arr.ndim() != 2)
        throw py::value_error(
            want + " (height, width), got shape " + shape_of(in.arr) +
            (in.arr.ndim() == 3 ? " (a colour image? convert it to gray first)" : ""));
    const py::ssize_t h = in.arr.shape(0), w = in.arr.shape(1);
    if (h == 0 || w == 0)
        throw py::value_error(what + " is empty, shape " + shape_of(in.arr));
    const py::ssize_t s0 = in.arr.strides(0), s1 = in.arr.strides(1);
    // Larger sizes are refused by the library with its own limits; these keep
    // the narrowing to int exact.
    if (h > (1 << 30) || w > (1 << 30))
        throw py::value_error(what + ": shape " + shape_of(in.arr) + " is too large");
    in.view.width = static_cast<int>(w);
    in.view.height = static_cast<int>(h);
    const auto* base = static_cast<const T*>(in.arr.data());
    if (s1 == static_cast<py::ssize_t>(sizeof(T)) && s0 >= s1 * w &&
        s0 % static_cast<py::ssize_t>(sizeof(T)) == 0 &&
        reinterpret_cast<std::uintptr_t>(base) % alignof(T) == 0) {
        in.view.data = base;
        in.view.stride = s0;
        return in;
    }
    in.copy.resize(in.view.width, in.view.height);
    const auto* bytes = static_cast<const unsigned char*>(in.arr.data());
    for (py::ssize_t y = 0; y < h; ++y) {
        T* row = in.copy.data() + y * (in.copy.stride() / static_cast<py::ssize_t>(sizeof(T)));
        for (py::ssize_t x = 0; x < w; ++x)
            std::memcpy(&row[x], bytes + y * s0 + x * s1, sizeof(T));
    }
    in.view.data = in.copy.data();
    in.view.stride = in.copy.stride();
    return in;
}

}  // namespace

PlaneInput<uint8_t> gray_input(const py::handle& obj, const std::string& what) {
    return plane_input<uint8_t>(obj, what, "uint8");
}

PlaneInput<uint16_t> plane16_input(const py::handle& obj, const std::string& what) {
    return plane_input<uint16_t>(obj, what, "uint16");
}

py::array_t<double> doubles(const double* values, std::initializer_list<py::ssize_t> shape) {
    py::array_t<double> a{std::vector<py::ssize_t>(shape)};
    std::memcpy(a.mutable_data(), values, static_cast<std::size_t>(a.size()) * sizeof(double));
    return a;
}

}  // namespace zt::py_binding
