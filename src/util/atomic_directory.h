#pragma once
// Builds an output folder next to its final place and swaps it in on Commit(), so a failed or
// interrupted run leaves an earlier good output untouched and never a half-written one. Without
// Commit() the temporary folder is removed; one left by a killed process is removed by the next
// AtomicDirectory for the same path.

#include <string>

namespace lvba {

class AtomicDirectory {
 public:
  // Throws IoError when the parent folder cannot be written.
  explicit AtomicDirectory(std::string final_path);
  ~AtomicDirectory();
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;

  // Where to write now.
  const std::string& path() const { return temp_path_; }
  // Replaces final_path (an earlier output moves aside first and is removed after the swap).
  void Commit();

 private:
  std::string final_path_;
  std::string temp_path_;
  bool committed_ = false;
};

}  // namespace lvba
