#pragma once
// The one name table of each enum that files, flags or messages spell out. An enum E opts in by
// declaring, in its own namespace (found by argument-dependent lookup),
//
//   const std::vector<EnumName<E>>& enum_names(E);
//
// and then reads and writes as its names everywhere: name_of, parse_enum, the JSON field
// lists (data/json_fields.h) and the training settings.
#include <algorithm>
#include <string>
#include <vector>

#include "seil/core/error.h"

namespace seil {

// "a, b, c" (or "a, b or c" with last_separator " or "): how messages and help texts list names.
inline std::string name_list(const std::vector<std::string>& names, const std::string& last_separator = ", ") {
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i) {
    list += (i == 0 ? "" : i + 1 == names.size() ? last_separator : ", ") + names[i];
  }
  return list;
}

template <typename E>
struct EnumName {
  E value;
  const char* name;
};

template <typename E>
const char* name_of(E value) {
  for (const EnumName<E>& n : enum_names(E{})) {
    if (n.value == value) return n.name;
  }
  return "?";  // only a value cast from outside the enum's range
}

template <typename E>
std::vector<std::string> enum_name_list() {
  std::vector<std::string> names;
  for (const EnumName<E>& n : enum_names(E{})) names.emplace_back(n.name);
  return names;
}

// True and `*value` set if `name` is one of E's names.
template <typename E>
bool enum_from_name(const std::string& name, E* value) {
  for (const EnumName<E>& n : enum_names(E{})) {
    if (name == n.name) {
      *value = n.value;
      return true;
    }
  }
  return false;
}

// "a, b or c": how messages list E's names.
template <typename E>
std::string enum_names_text() {
  return name_list(enum_name_list<E>(), " or ");
}

// E named `name`; throws seil::Error "unknown WHAT 'x' (known: a, b or c)" otherwise.
template <typename E>
E parse_enum(const std::string& name, const std::string& what) {
  E value{};
  if (!enum_from_name(name, &value))
    throw Error("unknown " + what + " '" + name + "' (known: " + enum_names_text<E>() + ")");
  return value;
}

}  // namespace seil
