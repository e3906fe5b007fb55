// pilqr._pilqr: the compiled core of the pilqr Python package. The public
// API is the pure-Python package around it (python/pilqr/__init__.py).
#include <pybind11/pybind11.h>

#include <string>

#include "bindings.hpp"
#include "pilqr/io/input_error.hpp"
#include "pilqr/version.hpp"

namespace pilqr::python {

void registerErrors(py::module_& m) {
  // pilqr.InputError(ValueError): a bad scenario, result or argument, with the
  // CLI's message; .source, .line (0 when unknown) and .field as on the C++ side.
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object type = py::reinterpret_borrow<py::object>(input_error.ptr());
      py::object error = type(py::str(e.what()));
      error.attr("source") = e.source();
      error.attr("line") = e.line();
      error.attr("field") = e.field();
      PyErr_SetObject(input_error.ptr(), error.ptr());
    }
  });
}

}  // namespace pilqr::python

PYBIND11_MODULE(_pilqr, m) {
  m.doc() = "pilqr's compiled core (use the pilqr package)";
  m.attr("__version__") = std::string(pilqr::version());
  pilqr::python::registerErrors(m);
  pilqr::python::registerGame(m);
  pilqr::python::registerSolve(m);
  pilqr::python::registerBatch(m);
}
