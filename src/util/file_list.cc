#include "util/file_list.h"

#include <algorithm>
#include <filesystem>

#include "util/error.h"

namespace lvba {

std::vector<std::string> SortedFilesIn(const std::string& dir,
                                       const std::function<bool(const std::string& path)>& accept) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw IoError(dir + ": folder not found");
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string path = entry.path().string();
    if (fs::is_regular_file(entry.path()) && accept(path)) files.push_back(path);
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<std::string> SortedFilesWithExtension(const std::string& dir, const std::string& ext) {
  return SortedFilesIn(dir, [&](const std::string& path) {
    return std::filesystem::path(path).extension() == ext;
  });
}

}  // namespace lvba
