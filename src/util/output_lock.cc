#include "util/output_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "util/output_folder.h"
#include "util/termination.h"

namespace lvba {

namespace {

std::string ReadHolder(int fd) {
  char text[32] = {};
  const ssize_t n = ::pread(fd, text, sizeof(text) - 1, 0);
  std::string pid = n > 0 ? std::string(text, static_cast<size_t>(n)) : "";
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid.empty() ? "unknown" : pid;
}

}  // namespace

OutputLock::OutputLock(const std::string& out) : path_(out + ".lock") {
  // The file can be removed by its holder between our open and our flock: then we hold a lock on a
  // file nobody else will see, so the path is checked to still name the locked file.
  for (;;) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      throw IoError(out + ": cannot create the output folder (its lock file " + path_ + ": " + std::strerror(errno) + ")");
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      const std::string holder = ReadHolder(fd_);
      ::close(fd_);
      if (error == EWOULDBLOCK) {
        throw OutputFolderError(out + ": another lvba (pid " + holder + ") is writing this output now (" + path_ +
                                "); wait for it to finish or choose another --out");
      }
      throw IoError(path_ + ": cannot lock (" + std::strerror(error) + ")");
    }
    struct stat held {}, named {};
    if (::fstat(fd_, &held) == 0 && ::stat(path_.c_str(), &named) == 0 && held.st_ino == named.st_ino &&
        held.st_dev == named.st_dev) {
      break;
    }
    ::close(fd_);
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  // The pid only serves a refused writer's message: the lock holds without it.
  [[maybe_unused]] const bool noted =
      ::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, pid.data(), pid.size(), 0) == static_cast<ssize_t>(pid.size());
  RegisterTemporary(path_);
}

OutputLock::~OutputLock() {
  // Unlinked while still held, so no other process can lock the old file after we release it.
  UnregisterTemporary(path_);
  ::unlink(path_.c_str());
  ::close(fd_);
}

}  // namespace lvba
