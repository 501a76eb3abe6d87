#include "flag_checks.h"

#include <charconv>
#include <cstdint>
#include <string>

namespace seil::app {
namespace {

// True if `text` is, all of it, a decimal integer that fits T.
template <typename T>
bool parse_whole(const std::string& text, T* value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  return !text.empty() && ec == std::errc() && ptr == end;
}

}  // namespace

CLI::Validator seed_value() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        if (!parse_whole(text, &v)) return "a seed is a decimal integer from 0 to 18446744073709551615, got " + text;
        return "";
      },
      "UINT64", "seed");
}

CLI::Validator int_in(int lo, int hi) {
  const std::string bounds =
      hi == INT_MAX ? "at least " + std::to_string(lo) : "from " + std::to_string(lo) + " to " + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, bounds](std::string& text) -> std::string {
        int v = 0;
        if (!parse_whole(text, &v)) {
          return "expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got " + text;
        }
        if (v < lo || v > hi) return "must be " + bounds + ", got " + text;
        return "";
      },
      hi == INT_MAX ? ">= " + std::to_string(lo) : std::to_string(lo) + ".." + std::to_string(hi), bounds);
}

}  // namespace seil::app
