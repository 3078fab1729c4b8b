#include "util/atomic_directory.h"

#include <filesystem>

#include "util/atomic_file.h"
#include "util/error.h"

namespace lvba {

namespace fs = std::filesystem;

AtomicDirectory::AtomicDirectory(std::string final_path)
    : final_path_(fs::path(final_path).lexically_normal().string()) {
  if (!final_path_.empty() && final_path_.back() == '/') final_path_.pop_back();
  temp_path_ = TemporarySibling(final_path_);
  std::error_code ec;
  const fs::path parent = fs::absolute(final_path_).parent_path();
  fs::create_directories(parent, ec);
  if (!ec) fs::create_directory(temp_path_, ec);
  if (ec) throw IoError(final_path_ + ": cannot create the output folder (" + ec.message() + ")");
}

AtomicDirectory::~AtomicDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_path_, ec);
  }
}

void AtomicDirectory::Commit() {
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
