#include "seil/core/output_dir.h"

#include <filesystem>

#include "seil/core/error.h"

namespace seil {

void prepare_out_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw Error(dir + ": --out exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the output folder: " + ec.message());
}

}  // namespace seil
