#include "seil/data/json_file.h"

#include <filesystem>
#include <fstream>

#include "seil/core/error.h"

namespace seil {

void write_text_file(const std::string& path, const std::string& text) {
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial);
    if (!out) throw Error(path + ": cannot write");
    out << text;
    if (!out) throw Error(path + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) throw Error(path + ": cannot move into place: " + ec.message());
}

void write_json(const std::string& path, const nlohmann::json& value) { write_text_file(path, value.dump(2) + "\n"); }

}  // namespace seil
