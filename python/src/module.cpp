// The codex Python extension (codex._core): codex's C++ parts on NumPy arrays. The package
// codex/__init__.py re-exports it; codex/mujoco.py adds the Gymnasium-style environment.
#include <codex/error.hpp>

#include <pybind11/pybind11.h>

namespace codex::python {
namespace py = pybind11;
void bind_metrics(py::module_& m);
void bind_synthesis(py::module_& m);
void bind_search(py::module_& m);
#ifdef CODEX_PYTHON_HAS_MUJOCO
void bind_environment(py::module_& m);
#endif
}  // namespace codex::python

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  m.doc() = "codex: compositional dexterous functional manipulation (C++ core)";
  // codex's errors name what was wrong; they reach Python as ValueError with that message.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const codex::Error& e) {
      std::string what = e.what();
      if (what.rfind("codex: ", 0) == 0) what.erase(0, 7);
      PyErr_SetString(PyExc_ValueError, what.c_str());
    }
  });
  codex::python::bind_metrics(m);
  codex::python::bind_synthesis(m);
  codex::python::bind_search(m);
#ifdef CODEX_PYTHON_HAS_MUJOCO
  codex::python::bind_environment(m);
  m.attr("has_mujoco") = true;
#else
  m.attr("has_mujoco") = false;
#endif
}
