#include "util/run_log.h"

#include <cstdio>
#include <iostream>

#include "util/atomic_file.h"

namespace lvba {

RunLog::RunLog(bool quiet) : quiet_(quiet), start_(std::chrono::steady_clock::now()) {}

double RunLog::Seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void RunLog::Add(const std::string& line) {
  char stamp[32];
  std::snprintf(stamp, sizeof(stamp), "[%9.2f s] ", Seconds());
  std::lock_guard<std::mutex> lock(mutex_);
  lines_.push_back(stamp + line);
  if (!quiet_) std::cerr << "lvba: " << line << "\n";
}

void RunLog::Info(const std::string& line) { Add(line); }
void RunLog::Warn(const std::string& line) { Add("warning: " + line); }

void RunLog::WriteTo(const std::string& path) const {
  AtomicFile file(path, false);
  std::lock_guard<std::mutex> lock(mutex_);
  for (const std::string& line : lines_) file.stream() << line << "\n";
  file.Commit();
}

}  // namespace lvba
