#pragma once
// One exception type for every user-facing failure: its message is the one line the
// command-line program prints before exiting non-zero.
#include <stdexcept>
#include <string>

namespace seil {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// "FILE: field 'NAME': MESSAGE" -- the shape of every bad-input message.
Error file_error(const std::string& file, const std::string& field, const std::string& message);

}  // namespace seil
