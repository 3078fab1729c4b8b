#pragma once
// One writer per output folder. Two `lvba run --out OUT` at once would each build OUT.tmp-* and the
// later commit would silently replace the earlier; a chunked run's resume would even share the
// chunk runs. The writer holds an flock(2) on `OUT.lock` beside OUT while it works; a second one is
// refused at once with the holder's pid. The lock file is removed when the writer finishes; a
// killed writer's lock is released by the kernel and its file taken over by the next run.

#include <string>

namespace lvba {

class OutputLock {
 public:
  // Throws OutputFolderError when another process holds the lock, IoError when the lock file
  // cannot be created.
  explicit OutputLock(const std::string& out);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace lvba
