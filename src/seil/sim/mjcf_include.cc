#include "seil/sim/mjcf_include.h"

#include <algorithm>
#include <vector>

#include "seil/core/error.h"

namespace seil::sim {
namespace {

constexpr auto npos = std::string::npos;

// Position of the next `token` at or after `from` outside XML comments, or npos.
size_t find_outside_comments(const std::string& text, const std::string& token, size_t from) {
  while (true) {
    const size_t hit = text.find(token, from);
    const size_t comment = text.find("<!--", from);
    if (hit == npos || comment == npos || hit < comment) return hit;
    const size_t end = text.find("-->", comment + 4);
    if (end == npos) return npos;
    from = end + 3;
  }
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// What an include of `text` stands for: the children of its root <mujoco> element.
std::string root_children(const std::string& name, const std::string& text) {
  size_t open = find_outside_comments(text, "<mujoco", 0);
  while (open != npos && !(is_space(text[open + 7]) || text[open + 7] == '>' || text[open + 7] == '/')) {
    open = find_outside_comments(text, "<mujoco", open + 7);
  }
  const size_t open_end = open == npos ? npos : text.find('>', open);
  if (open_end == npos) throw Error("mjcf: '" + name + "' has no <mujoco> root element");
  if (text[open_end - 1] == '/') return "";
  const size_t close = text.rfind("</mujoco>");
  if (close == npos || close < open_end) throw Error("mjcf: '" + name + "' has no </mujoco> closing its root");
  size_t begin = open_end + 1;
  if (begin < close && text[begin] == '\n') ++begin;  // keep the children's lines whole
  return text.substr(begin, close - begin);
}

// The file an include element names: the value of its `file` attribute.
std::string included_name(const std::string& name, const std::string& element) {
  const size_t attr = element.find("file=");
  const char quote = attr == npos ? '\0' : element[attr + 5];
  const size_t value_end = quote == '"' || quote == '\'' ? element.find(quote, attr + 6) : npos;
  if (value_end == npos || value_end == attr + 6) {
    throw Error("mjcf: malformed " + element + " in '" + name + "' (expected <include file=\"NAME\"/>)");
  }
  return element.substr(attr + 6, value_end - attr - 6);
}

std::string known_names(const MjcfFiles& files) {
  std::string out;
  for (const auto& [name, text] : files) out += (out.empty() ? "" : ", ") + name;
  return out;
}

std::string expand(const std::string& name, const std::string& text, const MjcfFiles& files,
                   std::vector<std::string>& stack) {
  stack.push_back(name);
  std::string out;
  size_t from = 0;
  for (size_t at; (at = find_outside_comments(text, "<include", from)) != npos;) {
    const size_t end = text.find('>', at);
    if (end == npos || text[end - 1] != '/' || !is_space(text[at + 8])) {
      const std::string element = text.substr(at, end == npos ? 40 : end + 1 - at);
      throw Error("mjcf: malformed " + element + " in '" + name + "' (expected <include file=\"NAME\"/>)");
    }
    const std::string included = included_name(name, text.substr(at, end + 1 - at));
    const auto file = files.find(included);
    if (file == files.end()) {
      throw Error("mjcf: '" + name + "' includes '" + included + "', which is not a scene file (those are " +
                  known_names(files) + ")");
    }
    if (std::find(stack.begin(), stack.end(), included) != stack.end()) {
      throw Error("mjcf: '" + included + "' includes itself (through '" + name + "')");
    }
    // An include alone on its line goes with its indentation and line end: the included lines
    // bring their own.
    size_t line_start = at;
    while (line_start > from && (text[line_start - 1] == ' ' || text[line_start - 1] == '\t')) --line_start;
    const bool own_line = (line_start == 0 || text[line_start - 1] == '\n') && text.compare(end + 1, 1, "\n") == 0;
    const size_t cut = own_line ? line_start : at;
    out += text.substr(from, cut - from);
    out += expand(included, root_children(included, file->second), files, stack);
    from = own_line ? end + 2 : end + 1;
  }
  out += text.substr(from);
  stack.pop_back();
  return out;
}

}  // namespace

void add_mjcf_files(MjcfFiles& files, const MjcfFiles& more) {
  for (const auto& [name, text] : more) {
    if (!files.emplace(name, text).second) throw Error("mjcf: two scene files named '" + name + "'");
  }
}

std::string expand_mjcf_includes(const std::string& file, const MjcfFiles& files) {
  const auto it = files.find(file);
  if (it == files.end()) throw Error("mjcf: no scene file '" + file + "' (the files are " + known_names(files) + ")");
  std::vector<std::string> stack;
  return expand(file, it->second, files, stack);
}

}  // namespace seil::sim
