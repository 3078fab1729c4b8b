#include "util/readable_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "util/error.h"

namespace lvba {

std::string WhyUnreadable(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno == ENOENT ? "no such file" : std::strerror(errno);
  struct stat st {};
  const bool stat_ok = ::fstat(fd, &st) == 0;
  const int stat_errno = errno;
  ::close(fd);
  if (!stat_ok) return std::strerror(stat_errno);
  if (S_ISDIR(st.st_mode)) return "a folder, not a file";
  if (!S_ISREG(st.st_mode)) return "not a regular file";
  return "";
}

void RequireReadableFile(const std::string& path, const std::string& what) {
  const std::string why = WhyUnreadable(path);
  if (!why.empty()) throw IoError(path + ": cannot read " + what + " (" + why + ")");
}

}  // namespace lvba
