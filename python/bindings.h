#pragma once
// What the binding files of the `seil` Python module share: one binder per concern (module.cc
// calls them), the conversions between seil's JSON summaries and Python objects, and the way a
// long call runs (without the GIL, stoppable by Ctrl-C).
#include <pybind11/pybind11.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace seil::python {

namespace py = pybind11;

void bind_env(py::module_& m);
void bind_data(py::module_& m);
void bind_buffer(py::module_& m);
void bind_policy(py::module_& m);
void bind_jobs(py::module_& m);

py::object to_python(const nlohmann::json& j);
nlohmann::json to_json(const py::handle& object);

// Runs `work` without the GIL and with seil's SIGINT handler in place of Python's: Python can
// act on Ctrl-C only between bytecodes, which a call that runs for minutes never reaches, while
// seil's long jobs stop cleanly at their next safe point (core/interrupt.h). A stop becomes
// KeyboardInterrupt with seil's message.
void run_interruptible(const std::function<void()>& work);

// Calls `work`; a seil::Error about `path` while no such file exists becomes FileNotFoundError
// with the same message (the others keep their ValueError).
void with_file(const std::string& path, const std::function<void()>& work);

}  // namespace seil::python
