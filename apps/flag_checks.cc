#include "flag_checks.h"

#include <charconv>
#include <cstdint>
#include <string>

namespace seil::app {

CLI::Validator seed_value() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (text.empty() || ec != std::errc() || ptr != end) {
          return "a seed is a decimal integer from 0 to 18446744073709551615, got " + text;
        }
        return "";
      },
      "UINT64", "seed");
}

CLI::Validator at_least(long long lo) {
  return CLI::Validator(
      [lo](std::string& text) -> std::string {
        long long v = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (ec == std::errc() && ptr == end && v >= lo) return "";
        if (ec == std::errc() && ptr == end) return "must be at least " + std::to_string(lo) + ", got " + text;
        return "expected an integer of at least " + std::to_string(lo) + ", got " + text;
      },
      ">= " + std::to_string(lo), "at least " + std::to_string(lo));
}

}  // namespace seil::app
