#pragma once
// Whether a path is a file this process can read, said as the one line a user needs. std::ifstream
// opens a folder without complaint and then throws std::ios_base::failure ("basic_filebuf::
// underflow ... Is a directory") on the first read, which names no file: every reader checks its
// file here first.

#include <string>

namespace lvba {

// "" when `path` is a regular file (or a link to one) that opens for reading; otherwise why not:
// "no such file", "a folder, not a file", "Permission denied", "Too many levels of symbolic links".
std::string WhyUnreadable(const std::string& path);

// Throws IoError "PATH: cannot read WHAT (REASON)" unless WhyUnreadable(path) is "".
void RequireReadableFile(const std::string& path, const std::string& what);

}  // namespace lvba
