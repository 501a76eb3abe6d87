#pragma once
#include <string>

namespace seil {

// Creates DIR (and parents) for a command's output; throws seil::Error if it cannot, or if
// DIR is a file.
void prepare_out_dir(const std::string& dir);

}  // namespace seil
