#include "util/progress.h"

#include <unistd.h>

#include <cstdio>

namespace lvba {
namespace {
std::atomic<bool> g_quiet{false};
}

void Progress::SetQuiet(bool quiet) { g_quiet = quiet; }
bool Progress::IsQuiet() { return g_quiet; }

Progress::Progress(std::string stage, size_t total, bool quiet)
    : stage_(std::move(stage)),
      total_(total),
      quiet_(quiet || g_quiet),
      terminal_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

Progress::~Progress() { Print(done_.load(), true); }

void Progress::Tick(size_t n) {
  const size_t done = done_ += n;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  const bool step = total_ > 0 && (done - last_printed_done_) * 10 >= total_;
  if ((terminal_ && since > 0.2) || (!terminal_ && (step || since > 10.0))) Print(done, false);
}

void Progress::Print(size_t done, bool final) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  char tail[64] = "";
  if (final) {
    std::snprintf(tail, sizeof(tail), ", %.1f s", elapsed);
  } else if (rate > 0 && total_ > done) {
    std::snprintf(tail, sizeof(tail), ", ETA %.0f s", (total_ - done) / rate);
  }
  char line[256];
  std::snprintf(line, sizeof(line), "%s: %zu/%zu (%.1f/s%s)", stage_.c_str(), done, total_, rate, tail);
  if (terminal_) {
    std::fprintf(stderr, "\r%s\033[K%s", line, final ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line);
  }
  last_print_ = now;
  last_printed_done_ = done;
}

}  // namespace lvba
