#pragma once
// Builds an output folder next to its final place and swaps it in on Commit(), so a failed or
// interrupted run leaves an earlier good output untouched and never a half-written one. Without
// Commit() the temporary folder is removed; one left by a killed process is removed by the next
// AtomicDirectory for the same path; one removed by a termination signal at once
// (util/termination.h). While it lives it holds OUT's lock (util/output_lock.h): a second writer
// of the same OUT is refused. The rules (util/output_folder.h) say what it may replace; the folder
// it builds carries their command's marker.

#include <optional>
#include <string>

#include "util/output_folder.h"
#include "util/output_lock.h"

namespace lvba {

class AtomicDirectory {
 public:
  // Throws OutputFolderError when `rules` forbid replacing final_path, IoError when the parent
  // folder cannot be written.
  AtomicDirectory(std::string final_path, OutputFolderRules rules);
  ~AtomicDirectory();
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;

  // Where to write now.
  const std::string& path() const { return temp_path_; }
  // Replaces final_path: swapped with an earlier output in one rename (renameat2 RENAME_EXCHANGE,
  // so OUT never goes missing), which is then removed. The rules are checked again: the folder may
  // have changed while the output was being built.
  void Commit();

 private:
  void RemoveTemporary();

  std::string final_path_;
  OutputFolderRules rules_;
  std::optional<OutputLock> lock_;
  std::string temp_path_;
  bool committed_ = false;
};

}  // namespace lvba
