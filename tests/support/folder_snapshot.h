#pragma once
// What a run left in a folder: every file's content (and every link's target) by relative path,
// to compare before and after a failed or stopped run; and the temporaries and locks that no
// finished or stopped run may leave.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "support/read_file.h"

namespace lvba::testing {

inline std::map<std::string, std::string> FolderSnapshot(const std::string& dir) {
  namespace fs = std::filesystem;
  std::map<std::string, std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().lexically_relative(dir).string();
    if (e.is_symlink()) {
      files[name] = "-> " + fs::read_symlink(e.path()).string();
    } else if (e.is_regular_file()) {
      files[name] = ReadText(e.path().string());
    }
  }
  return files;
}

// "*.tmp-*" and "*.lock" anywhere below `dir` (links are not followed).
inline std::vector<std::string> TemporariesBelow(const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<std::string> found;
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied);
       it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = it->path().filename().string();
    if (name.find(".tmp-") != std::string::npos || (name.size() > 5 && name.compare(name.size() - 5, 5, ".lock") == 0)) {
      found.push_back(it->path().string());
    }
    if (it->is_symlink()) it.disable_recursion_pending();
  }
  return found;
}

}  // namespace lvba::testing
