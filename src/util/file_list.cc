#include "util/file_list.h"

#include <algorithm>
#include <filesystem>

#include "util/error.h"
#include "util/readable_file.h"

namespace lvba {

std::vector<std::string> SortedFilesIn(const std::string& dir,
                                       const std::function<bool(const std::string& path)>& accept) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw IoError(dir + ": folder not found");
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string path = entry.path().string();
    if (!accept(path)) continue;
    // A folder, a broken link or a link loop under a data file's name is a damaged recording: said
    // here, naming it, rather than skipped into a count mismatch that names only the folder.
    const std::string why = WhyUnreadable(path);
    if (!why.empty()) throw IoError(path + ": cannot read it (" + why + ")");
    files.push_back(path);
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
