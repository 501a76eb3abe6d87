#include "seil/core/error.h"

namespace seil {

Error file_error(const std::string& file, const std::string& field, const std::string& message) {
  std::string text = file;
  if (!field.empty()) text += ": field '" + field + "'";
  return Error(text + ": " + message);
}

}  // namespace seil
