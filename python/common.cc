#include <signal.h>

#include <filesystem>
#include <mutex>

#include "bindings.h"
#include "seil/core/error.h"
#include "seil/core/interrupt.h"

namespace seil::python {

py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

nlohmann::json to_json(const py::handle& object) {
  if (object.is_none()) return nlohmann::json::object();
  const std::string text = py::str(py::module_::import("json").attr("dumps")(object));
  return nlohmann::json::parse(text);
}

namespace {

// seil's handler replaces Python's for SIGINT and SIGTERM while any long call runs (several
// Python threads may run one at a time: the first in installs, the last out restores).
class SignalScope {
 public:
  SignalScope() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (depth_++ == 0) {
      sigaction(SIGINT, nullptr, &saved_int_);
      sigaction(SIGTERM, nullptr, &saved_term_);
      install_interrupt_handler();
    }
  }
  ~SignalScope() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (--depth_ == 0) {
      sigaction(SIGINT, &saved_int_, nullptr);
      sigaction(SIGTERM, &saved_term_, nullptr);
    }
  }
  SignalScope(const SignalScope&) = delete;
  SignalScope& operator=(const SignalScope&) = delete;

 private:
  static inline std::mutex mutex_;
  static inline int depth_ = 0;
  static inline struct sigaction saved_int_, saved_term_;
};

}  // namespace

void run_interruptible(const std::function<void()>& work) {
  std::string stopped;
  {
    const SignalScope signals;
    const py::gil_scoped_release release;
    try {
      work();
    } catch (const Error& e) {
      if (!interrupt_requested()) throw;
      stopped = e.what();
    }
  }
  if (interrupt_requested()) {
    clear_interrupt();
    PyErr_SetString(PyExc_KeyboardInterrupt, stopped.empty() ? "interrupted" : stopped.c_str());
    throw py::error_already_set();
  }
}

void with_file(const std::string& path, const std::function<void()>& work) {
  try {
    work();
  } catch (const Error& e) {
    std::error_code ec;
    if (std::filesystem::exists(path, ec) || ec) throw;
    PyErr_SetString(PyExc_FileNotFoundError, e.what());
    throw py::error_already_set();
  }
}

}  // namespace seil::python
