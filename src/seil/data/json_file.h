#pragma once
// Writing a run's JSON files (config.json, summary.json, ...) atomically: PATH.partial,
// then rename, so that a reader never sees half a file.
#include <nlohmann/json.hpp>
#include <string>

namespace seil {

// Throws seil::Error naming the file when it cannot be written or moved into place.
void write_json(const std::string& path, const nlohmann::json& value);

}  // namespace seil
