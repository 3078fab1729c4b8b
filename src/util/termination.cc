#include "util/termination.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <set>
#include <thread>

namespace lvba {

namespace {

std::recursive_mutex& RegistryMutex() {
  static std::recursive_mutex mutex;
  return mutex;
}

std::set<std::string>& Registry() {
  static std::set<std::string> paths;
  return paths;
}

int signal_pipe[2] = {-1, -1};

extern "C" void OnTerminationSignal(int signal) {
  const int saved = errno;
  const unsigned char byte = static_cast<unsigned char>(signal);
  // Nothing to do if the pipe is full: a signal is already on its way to the watcher.
  [[maybe_unused]] const ssize_t written = ::write(signal_pipe[1], &byte, 1);
  errno = saved;
}

// Removes a folder another thread may still be writing into: a file created between the listing
// and the rmdir makes it fail, so it is tried a few times.
void RemoveTree(const std::string& path) {
  for (int attempt = 0; attempt < 5; ++attempt) {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
    if (!ec && !std::filesystem::exists(std::filesystem::symlink_status(path, ec))) return;
  }
}

[[noreturn]] void WatchForSignals() {
  unsigned char byte = 0;
  while (::read(signal_pipe[0], &byte, 1) != 1) {
  }
  const int signal = byte;
  // Never released: the process ends below, and no commit may start once cleanup has begun.
  RegistryMutex().lock();
  for (const std::string& path : Registry()) RemoveTree(path);
  const char* name = signal == SIGINT ? "SIGINT" : signal == SIGHUP ? "SIGHUP" : "SIGTERM";
  const std::string message = std::string("lvba: stopped by ") + name + "; outputs being written were removed\n";
  [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, message.data(), message.size());
  std::signal(signal, SIG_DFL);
  ::kill(::getpid(), signal);
  ::_exit(128 + signal);  // if the signal was blocked in this thread
}

}  // namespace

void InstallTerminationCleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (::pipe2(signal_pipe, O_CLOEXEC) != 0) return;  // then signals keep their default action
    ::fcntl(signal_pipe[1], F_SETFL, O_NONBLOCK);
    std::thread(WatchForSignals).detach();
    struct sigaction action {};
    action.sa_handler = OnTerminationSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    for (int signal : {SIGTERM, SIGINT, SIGHUP}) ::sigaction(signal, &action, nullptr);
  });
}

void RegisterTemporary(const std::string& path) {
  const std::lock_guard<std::recursive_mutex> lock(RegistryMutex());
  Registry().insert(path);
}

void UnregisterTemporary(const std::string& path) {
  const std::lock_guard<std::recursive_mutex> lock(RegistryMutex());
  Registry().erase(path);
}

std::unique_lock<std::recursive_mutex> HoldTemporaries() { return std::unique_lock<std::recursive_mutex>(RegistryMutex()); }

}  // namespace lvba
