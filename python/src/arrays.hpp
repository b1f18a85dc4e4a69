// NumPy argument checks shared by the binding's translation units: every array a user passes is
// checked for kind (real numbers), rank and shape before codex sees it, and refused with a
// ValueError that names the argument and the shape it must have.
#pragma once

#include <codex/error.hpp>
#include <codex/geometry/se3.hpp>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <initializer_list>
#include <string>

namespace codex::python {

namespace py = pybind11;

using DoubleArray = py::array_t<double, py::array::c_style>;

inline std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// `value` as a C-contiguous float64 array with shape `shape` (-1: any length). `expected` is the
// shape as the error message shows it, e.g. "(n, 3)". Lists and tuples are accepted; arrays of
// booleans, complex numbers, strings or objects are not.
inline DoubleArray real_array(const py::handle& value, const char* name,
                              std::initializer_list<py::ssize_t> shape, const char* expected) {
  const py::array any = py::array::ensure(value);
  if (!any) throw py::value_error(std::string(name) + " must be an array of shape " + expected);
  const char kind = any.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::value_error(std::string(name) + " must hold real numbers (shape " + expected +
                          "), got dtype " + std::string(py::str(any.dtype())));
  DoubleArray a = DoubleArray::ensure(any);
  bool ok = a && a.ndim() == static_cast<py::ssize_t>(shape.size());
  if (ok) {
    py::ssize_t k = 0;
    for (py::ssize_t want : shape) {
      if (want >= 0 && a.shape(k) != want) ok = false;
      ++k;
    }
  }
  if (!ok)
    throw py::value_error(std::string(name) + " must have shape " + expected + ", got " +
                          shape_text(any));
  return a;
}

inline Vector3 vector3(const py::handle& value, const char* name) {
  const DoubleArray a = real_array(value, name, {3}, "(3,)");
  return {a.at(0), a.at(1), a.at(2)};
}

inline py::array_t<double> pose_array(const Pose& T) {
  py::array_t<double> out({4, 4});
  auto m = out.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = T.matrix()(r, c);
  return out;
}

// A 4x4 homogeneous transform with a rotation block that is orthonormal to 1e-6 (codex's
// require_rigid names what is wrong otherwise).
inline Pose pose_from_array(const py::handle& value, const char* name) {
  const DoubleArray a = real_array(value, name, {4, 4}, "(4, 4)");
  const auto m = a.unchecked<2>();
  Pose T = Pose::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = m(r, c);
  if (m(3, 0) != 0 || m(3, 1) != 0 || m(3, 2) != 0 || m(3, 3) != 1)
    throw py::value_error(std::string(name) + ": the last row of a pose must be [0, 0, 0, 1]");
  require_rigid(name, T);
  return T;
}

}  // namespace codex::python
