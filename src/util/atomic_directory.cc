#include "util/atomic_directory.h"

#include <filesystem>

#include <cerrno>
#include <csignal>
#include <unistd.h>

#include "util/atomic_file.h"
#include "util/error.h"

namespace lvba {

namespace fs = std::filesystem;

namespace {

// Temporaries of runs that were killed (SIGKILL, power loss) are left beside the output; the next
// run removes those whose process is gone. Names are "<final>.tmp-<pid>-<n>" (TemporarySibling).
void RemoveStaleTemporaries(const std::string& final_path) {
  const fs::path final_fs(final_path);
  const fs::path parent = fs::absolute(final_fs).parent_path();
  const std::string prefix = final_fs.filename().string() + ".tmp-";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(parent, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const size_t dash = rest.find('-');
    long pid = 0;
    try {
      pid = std::stol(rest.substr(0, dash));
    } catch (const std::exception&) {
      continue;
    }
    if (pid <= 0 || pid == ::getpid() || (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH)) continue;
    std::error_code remove_ec;
    fs::remove_all(entry.path(), remove_ec);
  }
}

}  // namespace

AtomicDirectory::AtomicDirectory(std::string final_path, OutputFolderRules rules)
    : final_path_(fs::path(final_path).lexically_normal().string()), rules_(std::move(rules)) {
  if (!final_path_.empty() && final_path_.back() == '/') final_path_.pop_back();
  CheckOutputFolder(final_path_, rules_);
  temp_path_ = TemporarySibling(final_path_);
  std::error_code ec;
  const fs::path parent = fs::absolute(final_path_).parent_path();
  fs::create_directories(parent, ec);
  if (!ec) RemoveStaleTemporaries(final_path_);
  if (!ec) fs::create_directory(temp_path_, ec);
  if (ec) throw IoError(final_path_ + ": cannot create the output folder (" + ec.message() + ")");
  WriteOutputMarker(temp_path_, rules_.command);
}

AtomicDirectory::~AtomicDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_path_, ec);
  }
}

void AtomicDirectory::Commit() {
  CheckOutputFolder(final_path_, rules_);
  std::error_code ec;
  std::string old;
  if (fs::exists(final_path_)) {
    old = TemporarySibling(final_path_ + ".old");
    RenameOrThrow(final_path_, old);
  }
  RenameOrThrow(temp_path_, final_path_);
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace lvba
