#pragma once
// Progress of a long stage on stderr: "stage: done/total (rate/s, ETA)". On a terminal one line is
// rewritten in place; otherwise (logs, CI) a plain line is printed every 10% or 10 s.
// Thread-safe: workers may call Tick() concurrently.

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace lvba {

class Progress {
 public:
  Progress(std::string stage, size_t total, bool quiet = false);
  ~Progress();
  void Tick(size_t n = 1);

  // Global switch for --quiet.
  static void SetQuiet(bool quiet);
  static bool IsQuiet();

 private:
  void Print(size_t done, bool final);

  std::string stage_;
  size_t total_;
  bool quiet_;
  bool terminal_;
  std::atomic<size_t> done_{0};
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_, last_print_;
  size_t last_printed_done_ = 0;
};

}  // namespace lvba
