#pragma once
// Builds an output folder next to its final place and swaps it in on Commit(), so a failed or
// interrupted run leaves an earlier good output untouched and never a half-written one. Without
// Commit() the temporary folder is removed; one left by a killed process is removed by the next
// AtomicDirectory for the same path. The rules (util/output_folder.h) say what it may replace;
// the folder it builds carries their command's marker.

#include <string>

#include "util/output_folder.h"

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
  // Replaces final_path (an earlier output moves aside first and is removed after the swap). The
  // rules are checked again: the folder may have changed while the output was being built.
  void Commit();

 private:
  std::string final_path_;
  OutputFolderRules rules_;
  std::string temp_path_;
  bool committed_ = false;
};

}  // namespace lvba
