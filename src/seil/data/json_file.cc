#include "seil/data/json_file.h"

#include <cmath>
#include <fstream>
#include <sstream>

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

std::string json_excerpt(const nlohmann::json& value) {
  if (value.is_number_float() && !std::isfinite(value.get<double>())) {
    std::ostringstream out;
    out << value.get<double>();
    return out.str();
  }
  // replace: a string that is not UTF-8 (built by a program, not parsed) is shown, not thrown on.
  return text_excerpt(value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

std::string text_excerpt(const std::string& text) {
  constexpr std::size_t kShown = 80, kSlack = 40;
  if (text.size() <= kShown + kSlack) return text;
  std::size_t cut = kShown;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // not inside a UTF-8 character
  return text.substr(0, cut) + "... (" + std::to_string(text.size()) + " characters in all)";
}

void write_json(const std::string& path, const nlohmann::json& value) { write_text_file(path, value.dump(2) + "\n"); }

}  // namespace seil::data
