#pragma once
// Writing a run's JSON and text files (config.json, summary.json, results.csv, ...) atomically: PATH.partial,
// then rename, so that a reader never sees half a file.
#include <nlohmann/json.hpp>
#include <string>

namespace seil::data {

// Throws seil::Error naming the file when it cannot be written or moved into place.
void write_json(const std::string& path, const nlohmann::json& value);
// The same for any text (results.csv, table.md).
void write_text_file(const std::string& path, const std::string& text);

// Reads a JSON file; throws seil::Error "PATH: cannot read WHAT" or "PATH: not valid JSON (...)".
nlohmann::json read_json_file(const std::string& path, const std::string& what);

// A value as an error message shows it: its JSON (NaN and infinity by name, where nlohmann
// writes null), cut after about 80 characters with its whole length said, so that a wrong value
// of megabytes (a dataset's worth of numbers where one was meant) does not become the message.
std::string json_excerpt(const nlohmann::json& value);
// Text as an error message shows it, cut the same way: a key or a name that a program wrote
// megabytes long is named by its first 80 characters and its length.
std::string text_excerpt(const std::string& text);

}  // namespace seil::data
