#pragma once
// What every fuzz target shares: the input as a file (the readers take paths, as the program
// gives them; a file on tmpfs costs microseconds against a parse), and the rule that bad input
// must end in a seil::Error.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>

#include "seil/core/error.h"

namespace seil::fuzz {

// One file per process (libFuzzer's -fork and -jobs run several), removed at exit.
class InputFile {
 public:
  explicit InputFile(const std::string& name) {
    const std::filesystem::path shm("/dev/shm");
    const std::filesystem::path dir = std::filesystem::is_directory(shm) ? shm : std::filesystem::temp_directory_path();
    path_ = (dir / ("seil_fuzz_" + std::to_string(getpid()) + "_" + name)).string();
  }
  ~InputFile() { std::remove(path_.c_str()); }

  // Replaces the file's content with the input's bytes and returns its path.
  const std::string& write(const std::uint8_t* data, std::size_t size) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) {
      std::fprintf(stderr, "fuzz: cannot write %s\n", path_.c_str());
      std::abort();
    }
    return path_;
  }

 private:
  std::string path_;
};

// Runs `read`: a seil::Error is the correct answer to bad input; any other exception is a
// finding, reported with its type and aborted on so that libFuzzer keeps the input.
template <typename Read>
void expect_only_seil_errors(Read&& read) {
  try {
    read();
  } catch (const Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: %s escaped instead of seil::Error: %s\n", typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz: a non-std exception escaped instead of seil::Error\n");
    std::abort();
  }
}

}  // namespace seil::fuzz
