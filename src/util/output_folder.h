#pragma once
// Which folders an lvba command may replace with its output. Outputs are built beside their place
// and swapped in (AtomicDirectory), and the swap removes whatever stood there, so it may only remove
// what lvba itself wrote: a missing or empty folder, or an earlier output of the same command
// (recognised by the marker file every output carries). Anything else needs `--overwrite`, and even
// then OUT may never be, or contain, what the command reads (the dataset, its images and scans, the
// model being converted).

#include <string>
#include <vector>

#include "util/error.h"

namespace lvba {

// OUT is in the way: refused before any work is done (the CLI exits 2).
class OutputFolderError : public Error {
 public:
  using Error::Error;
};

// The marker file written into every output folder: {"format": "lvba-output", "command": ...}.
constexpr const char* kOutputMarkerFile = ".lvba-output.json";

struct OutputFolderRules {
  // The command that writes the folder ("run", "lidar-ba", ...): an earlier output of the same
  // command may be replaced, one of another command may not.
  std::string command;
  // Replace a folder that is neither empty nor an earlier output of `command`.
  bool overwrite = false;
  // Files and folders the command reads: OUT may never be or contain one of them.
  std::vector<std::string> inputs;
};

// Throws OutputFolderError with one line naming `out` and what is in the way.
void CheckOutputFolder(const std::string& out, const OutputFolderRules& rules);

// Writes the marker into `dir` (a folder being built; it moves with it).
void WriteOutputMarker(const std::string& dir, const std::string& command);

// The command named by `dir`'s marker, or "" when it has none (or an unreadable one).
std::string OutputMarkerCommand(const std::string& dir);

}  // namespace lvba
