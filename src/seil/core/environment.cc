#include "seil/core/environment.h"

#include <charconv>
#include <cstdlib>
#include <cstring>
#include <string>

#include "seil/core/error.h"

namespace seil {

std::optional<int> environment_int(const char* name, int lo, int hi) {
  const char* text = std::getenv(name);
  if (text == nullptr) return std::nullopt;
  int v = 0;
  const char* end = text + std::strlen(text);
  const auto [ptr, ec] = std::from_chars(text, end, v);
  if (ec != std::errc() || ptr != end || v < lo || v > hi) {
    throw Error(std::string(name) + ": expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
                ", got '" + text + "'");
  }
  return v;
}

}  // namespace seil
