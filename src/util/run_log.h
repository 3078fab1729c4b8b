#pragma once
// The run's log: each line goes to stderr at once (unless quiet) and is kept, with the seconds
// since the start, for OUT/lvba.log. Thread-safe.

#include <chrono>
#include <mutex>
#include <string>
#include <vector>

namespace lvba {

class RunLog {
 public:
  explicit RunLog(bool quiet = false);
  void Info(const std::string& line);
  void Warn(const std::string& line);
  void WriteTo(const std::string& path) const;
  double Seconds() const;

 private:
  void Add(const std::string& line);
  bool quiet_;
  std::chrono::steady_clock::time_point start_;
  mutable std::mutex mutex_;
  std::vector<std::string> lines_;
};

}  // namespace lvba
