#include "util/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "util/error.h"
#include "util/termination.h"

namespace lvba {

std::string TemporarySibling(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

void RenameOrThrow(const std::string& from, const std::string& to) {
  if (std::rename(from.c_str(), to.c_str()) != 0) {
    throw IoError(to + ": cannot rename " + from + " onto it: " + std::strerror(errno));
  }
}

AtomicFile::AtomicFile(std::string path, bool binary)
    : path_(std::move(path)), temp_path_(TemporarySibling(path_)) {
  RegisterTemporary(temp_path_);
  stream_.open(temp_path_, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
  if (!stream_) {
    const std::string reason = std::strerror(errno);
    UnregisterTemporary(temp_path_);
    throw IoError(path_ + ": cannot open for writing (" + reason + ")");
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    stream_.close();
    std::remove(temp_path_.c_str());
    UnregisterTemporary(temp_path_);
  }
}

void AtomicFile::Commit() {
  errno = 0;
  stream_.flush();
  if (!stream_) throw IoError(path_ + ": write failed (" + (errno ? std::strerror(errno) : "disk full or removed folder?") + ")");
  stream_.close();
  if (stream_.fail()) throw IoError(path_ + ": closing the file failed (" + (errno ? std::strerror(errno) : "disk full?") + ")");
  const auto hold = HoldTemporaries();
  RenameOrThrow(temp_path_, path_);
  committed_ = true;
  UnregisterTemporary(temp_path_);
}

}  // namespace lvba
