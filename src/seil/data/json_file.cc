#include "seil/data/json_file.h"

#include <fstream>

#include "seil/core/atomic_file.h"
#include "seil/core/error.h"

namespace seil::data {

void write_text_file(const std::string& path, const std::string& text) { write_file_atomically(path, text); }

nlohmann::json read_json_file(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot read " + what);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
}

void write_json(const std::string& path, const nlohmann::json& value) { write_text_file(path, value.dump(2) + "\n"); }

}  // namespace seil::data
