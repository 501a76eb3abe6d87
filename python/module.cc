// The `seil` extension module (imported through the seil package, python/seil/__init__.py).
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "seil/core/error.h"

namespace py = pybind11;

PYBIND11_MODULE(_seil, m) {
  m.doc() = "seil's C++ core: environments, demonstrations, training batches, policies and commands.";
  // Every seil failure is bad input or a bad file: ValueError, with the command line's message.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const seil::Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  seil::python::bind_env(m);
  seil::python::bind_data(m);
  seil::python::bind_buffer(m);
  seil::python::bind_policy(m);
  seil::python::bind_jobs(m);
}
