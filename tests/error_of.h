#pragma once
// The message of the seil::Error a call throws, for tests of error messages.
#include <functional>
#include <string>

#include "seil/core/error.h"

namespace seil::testing {

// What `f` throws as a seil::Error, or "no error".
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace seil::testing
