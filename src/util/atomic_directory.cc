#include "util/atomic_directory.h"

#include <filesystem>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/termination.h"

namespace lvba {

namespace fs = std::filesystem;

namespace {

// Temporaries of runs that were killed (SIGKILL, power loss) are left beside the output; the next
// run removes those whose process is gone. Names are "<final>[.old].tmp-<pid>-<n>" (TemporarySibling).
void RemoveStaleTemporaries(const std::string& final_path) {
  const fs::path final_fs(final_path);
  const fs::path parent = fs::absolute(final_fs).parent_path();
  // The output being built, and an earlier output moved aside by a commit without RENAME_EXCHANGE.
  const std::string prefixes[] = {final_fs.filename().string() + ".tmp-", final_fs.filename().string() + ".old.tmp-"};
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(parent, ec)) {
    const std::string name = entry.path().filename().string();
    const std::string* prefix = nullptr;
    for (const std::string& p : prefixes) {
      if (name.compare(0, p.size(), p) == 0) prefix = &p;
    }
    if (prefix == nullptr) continue;
    const std::string rest = name.substr(prefix->size());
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
  if (ec) throw IoError(final_path_ + ": cannot create the output folder (" + ec.message() + ")");
  lock_.emplace(final_path_);
  // Checked again under the lock: a writer that finished meanwhile may have changed OUT.
  CheckOutputFolder(final_path_, rules_);
  RemoveStaleTemporaries(final_path_);
  RegisterTemporary(temp_path_);
  fs::create_directory(temp_path_, ec);
  if (ec) {
    UnregisterTemporary(temp_path_);
    throw IoError(final_path_ + ": cannot create the output folder (" + ec.message() + ")");
  }
  try {
    WriteOutputMarker(temp_path_, rules_.command);
  } catch (...) {
    RemoveTemporary();
    throw;
  }
}

AtomicDirectory::~AtomicDirectory() {
  if (!committed_) RemoveTemporary();
}

void AtomicDirectory::RemoveTemporary() {
  std::error_code ec;
  fs::remove_all(temp_path_, ec);
  UnregisterTemporary(temp_path_);
}

void AtomicDirectory::Commit() {
  CheckOutputFolder(final_path_, rules_);
  std::string old;
  {
    const auto hold = HoldTemporaries();
    if (fs::exists(fs::symlink_status(final_path_))) {
      // temp and final swap places in one step; temp then names the earlier output.
      if (::renameat2(AT_FDCWD, temp_path_.c_str(), AT_FDCWD, final_path_.c_str(), RENAME_EXCHANGE) == 0) {
        old = temp_path_;
      } else {
        // A file system without RENAME_EXCHANGE: the earlier output moves aside first.
        old = TemporarySibling(final_path_ + ".old");
        RegisterTemporary(old);
        RenameOrThrow(final_path_, old);
        try {
          RenameOrThrow(temp_path_, final_path_);
        } catch (...) {
          std::rename(old.c_str(), final_path_.c_str());  // the earlier output back in its place
          UnregisterTemporary(old);
          throw;
        }
        UnregisterTemporary(temp_path_);
      }
    } else {
      RenameOrThrow(temp_path_, final_path_);
      UnregisterTemporary(temp_path_);
    }
    committed_ = true;
  }
  if (!old.empty()) {
    std::error_code ec;
    fs::remove_all(old, ec);
    UnregisterTemporary(old);
  }
}

}  // namespace lvba
