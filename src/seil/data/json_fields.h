#pragma once
// Structs as JSON through one list of their fields, so that a file's writer and its readers
// cannot disagree on a key:
//
//   template <class F> void fields(EvalRecord& s, F&& f) { f("step", s.step, 0, kMax); f("evals", s.evals); }
//   SEIL_JSON_FIELDS(EvalRecord)            // to_json, for nlohmann::json j = record;
//   parse_fields<EvalRecord>(j, "PATH")     // strict reading
//
// Reading is strict where nlohmann's own conversions are lax: an integer field takes only an
// integer that fits its type (not 1.5, not 3e9 for an int) and the field's range when its
// list gives one (f(key, value, lo, hi)), a real only a finite number, a
// string only a string, an enum only one of its names (core/enum_names.h); the error names the field ("PATH: field
// 'buffer/bytes': expected an integer from 0 to ..., got -1"). A missing key keeps the struct's default, so files
// written before a key existed still read.
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "seil/core/enum_names.h"
#include "seil/core/error.h"
#include "seil/data/json_file.h"

namespace seil::data {
namespace json_fields {

template <typename T>
struct is_vector : std::false_type {};
template <typename T>
struct is_vector<std::vector<T>> : std::true_type {};
template <typename T>
struct is_optional : std::false_type {};
template <typename T>
struct is_optional<std::optional<T>> : std::true_type {};

// A bad field: `field` is its path below the file's root ("buffer/bytes").
struct FieldError {
  std::string field, what;
};

template <typename T>
void read_value(const nlohmann::json& j, T& value, const std::string& field);

template <typename T>
std::string number_text(T v) {
  std::ostringstream out;
  out << v;
  return out.str();
}
class Reader {
 public:
  Reader(const nlohmann::json& j, std::string prefix) : j_(j), prefix_(std::move(prefix)) {}
  template <typename T>
  void operator()(const char* key, T& value) const {
    const auto it = j_.find(key);
    if (it != j_.end()) read_value(*it, value, prefix_ + key);
  }
  // A number that must lie in [lo, hi].
  template <typename T>
  void operator()(const char* key, T& value, T lo, T hi) const {
    const auto it = j_.find(key);
    if (it == j_.end()) return;
    const auto range = [&] {
      return std::string(std::is_integral_v<T> ? "expected an integer from " : "expected a number from ") +
             number_text(lo) + " to " + number_text(hi) + ", got " + json_excerpt(*it);
    };
    T v{};
    try {
      read_value(*it, v, prefix_ + key);
    } catch (const FieldError& e) {
      throw FieldError{e.field, range()};
    }
    if (v < lo || v > hi) throw FieldError{prefix_ + key, range()};
    value = v;
  }

 private:
  const nlohmann::json& j_;
  std::string prefix_;
};

template <typename T>
nlohmann::json write_value(const T& value);

class Writer {
 public:
  explicit Writer(nlohmann::json& j) : j_(j) {}
  template <typename T>
  void operator()(const char* key, const T& value) const {
    j_[key] = write_value(value);
  }
  template <typename T>
  void operator()(const char* key, const T& value, T, T) const {
    j_[key] = write_value(value);
  }

 private:
  nlohmann::json& j_;
};

template <typename T>
void read_value(const nlohmann::json& j, T& value, const std::string& field) {
  if constexpr (std::is_same_v<T, nlohmann::json>) {
    value = j;
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) throw FieldError{field, "expected true or false, got " + json_excerpt(j)};
    value = j.get<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    const long double lo = static_cast<long double>(std::numeric_limits<T>::min());
    const long double hi = static_cast<long double>(std::numeric_limits<T>::max());
    const auto range = [&] {
      return "expected an integer from " + std::to_string(std::numeric_limits<T>::min()) + " to " +
             std::to_string(std::numeric_limits<T>::max()) + ", got " + json_excerpt(j);
    };
    if (j.is_number_unsigned()) {
      const std::uint64_t v = j.get<std::uint64_t>();
      if (static_cast<long double>(v) > hi) throw FieldError{field, range()};
      value = static_cast<T>(v);
    } else if (j.is_number_integer()) {
      const std::int64_t v = j.get<std::int64_t>();
      if (static_cast<long double>(v) < lo || static_cast<long double>(v) > hi) throw FieldError{field, range()};
      value = static_cast<T>(v);
    } else {
      throw FieldError{field, range()};
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!j.is_number() || !std::isfinite(j.get<double>())) {
      throw FieldError{field, "expected a finite number, got " + json_excerpt(j)};
    }
    value = j.get<T>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!j.is_string()) throw FieldError{field, "expected a string, got " + json_excerpt(j)};
    value = j.get<std::string>();
  } else if constexpr (std::is_enum_v<T>) {
    if (!j.is_string() || !enum_from_name(j.get<std::string>(), &value)) {
      throw FieldError{field, "expected " + enum_names_text<T>() + ", got " + json_excerpt(j)};
    }
  } else if constexpr (is_optional<T>::value) {
    if (j.is_null()) {
      value.reset();
    } else {
      typename T::value_type inner{};
      read_value(j, inner, field);
      value = std::move(inner);
    }
  } else if constexpr (is_vector<T>::value) {
    if (!j.is_array()) throw FieldError{field, "expected an array, got " + std::string(j.type_name())};
    T out(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) read_value(j[i], out[i], field + "/" + std::to_string(i));
    value = std::move(out);
  } else {
    if (!j.is_object()) throw FieldError{field, "expected an object, got " + std::string(j.type_name())};
    fields(value, Reader(j, field.empty() ? "" : field + "/"));
  }
}

template <typename T>
nlohmann::json write_value(const T& value) {
  if constexpr (std::is_same_v<T, nlohmann::json> || std::is_arithmetic_v<T> || std::is_same_v<T, std::string>) {
    return value;
  } else if constexpr (std::is_enum_v<T>) {
    return name_of(value);
  } else if constexpr (is_optional<T>::value) {
    return value ? write_value(*value) : nlohmann::json(nullptr);
  } else if constexpr (is_vector<T>::value) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& v : value) out.push_back(write_value(v));
    return out;
  } else {
    nlohmann::json out = nlohmann::json::object();
    fields(const_cast<T&>(value), Writer(out));  // the writer only reads the fields
    return out;
  }
}

}  // namespace json_fields

// `j` as a T; throws seil::Error "SOURCE: field 'F': ..." naming the first bad field.
template <typename T>
T parse_fields(const nlohmann::json& j, const std::string& source) {
  T value{};
  try {
    json_fields::read_value(j, value, "");
  } catch (const json_fields::FieldError& e) {
    throw Error(source + (e.field.empty() ? ": " : ": field '" + e.field + "': ") + e.what);
  }
  return value;
}

// The keys of T's JSON object, for refusing unknown ones.
template <typename T>
std::vector<std::string> field_names() {
  std::vector<std::string> names;
  const nlohmann::json j = json_fields::write_value(T{});
  for (auto it = j.begin(); it != j.end(); ++it) names.push_back(it.key());
  return names;
}

// The reading helpers keep a struct's default for a missing key, which suits settings; where a
// missing key is a mistake (a calibration without its focal length) it is named here. Keys the
// format does not know are refused too: a misspelt optional key would silently keep its default.
// `prefix` is the object's path with a trailing '/' ("cameras/0/"), or empty for the root.
inline void check_keys(const nlohmann::json& j, const std::string& source, const std::string& prefix,
                       const std::vector<std::string>& known, const std::vector<std::string>& required) {
  const std::string where = prefix.empty() ? "" : prefix.substr(0, prefix.size() - 1);
  if (!j.is_object()) throw file_error(source, where, std::string("expected an object, got ") + j.type_name());
  for (const std::string& key : required) {
    if (!j.contains(key)) throw file_error(source, prefix + key, "missing");
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool is_known = false;
    for (const std::string& k : known) is_known = is_known || k == it.key();
    if (!is_known) throw file_error(source, prefix + text_excerpt(it.key()), "not a key of this file's format");
  }
}

}  // namespace seil::data

// nlohmann's to_json for a struct with fields(): `nlohmann::json j = value;` and write_json work.
#define SEIL_JSON_FIELDS(Type) \
  inline void to_json(nlohmann::json& j, const Type& value) { j = ::seil::data::json_fields::write_value(value); }
