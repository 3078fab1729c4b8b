#pragma once
// Regular files (or links to them) directly in a folder whose names satisfy a predicate, sorted by
// name. Throws IoError when the folder is missing, or when an accepted name is not a readable file
// (a folder, a broken link, a link loop, no read permission).

#include <functional>
#include <string>
#include <vector>

namespace lvba {

std::vector<std::string> SortedFilesIn(const std::string& dir,
                                       const std::function<bool(const std::string& path)>& accept);
// Shorthand for one extension, e.g. ".png" (case-sensitive, as the datasets name them).
std::vector<std::string> SortedFilesWithExtension(const std::string& dir, const std::string& ext);

}  // namespace lvba
