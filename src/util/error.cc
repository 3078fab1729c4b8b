#include "util/error.h"

namespace lvba {

std::string WhereInFile(const std::string& path, long line, const std::string& message) {
  if (line <= 0) return path + ": " + message;
  return path + ":" + std::to_string(line) + ": " + message;
}

}  // namespace lvba
