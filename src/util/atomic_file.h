#pragma once
// Writes a file so that readers only ever see the old content or the complete new content:
// data goes to a temporary sibling and is renamed over the target on Commit(). An AtomicFile
// destroyed without Commit() (an exception, a failed run) removes its temporary and leaves any
// earlier file untouched.

#include <fstream>
#include <string>

namespace lvba {

class AtomicFile {
 public:
  // binary=false opens the stream in text mode (no difference on Linux, kept for intent).
  explicit AtomicFile(std::string path, bool binary = true);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return stream_; }
  const std::string& temp_path() const { return temp_path_; }

  // Flushes, checks the stream and renames the temporary onto the target. Throws IoError.
  void Commit();

 private:
  std::string path_;
  std::string temp_path_;
  std::ofstream stream_;
  bool committed_ = false;
};

// A unique temporary sibling name for `path` (same folder, so rename() is atomic).
std::string TemporarySibling(const std::string& path);

// Renames `from` onto `to`, throwing IoError with both names on failure.
void RenameOrThrow(const std::string& from, const std::string& to);

}  // namespace lvba
