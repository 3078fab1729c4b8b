#include "util/termination.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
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

// Threads park in this handler while the watcher removes the temporaries: a writer still running
// would recreate a removed folder (`create_directories` of a file's parent does), and the
// re-raised signal would then leave it behind. The handler never returns; the process ends with
// the re-raised signal.
std::atomic<int> parked_threads{0};

extern "C" void OnParkSignal(int) {
  parked_threads.fetch_add(1);
  for (;;) ::pause();
}

int ParkSignal() { return SIGRTMIN + 4; }

// Calls visit(name) for each entry of the open folder fd but "." and "..". No allocation: other
// threads may be parked holding the allocator's lock.
template <typename Visit>
void ForEachEntry(int fd, Visit visit) {
  alignas(8) char buffer[4096];
  for (;;) {
    const ssize_t n = ::getdents64(fd, buffer, sizeof(buffer));
    if (n <= 0) return;
    for (ssize_t at = 0; at < n;) {
      const auto* entry = reinterpret_cast<const struct dirent64*>(buffer + at);
      at += entry->d_reclen;
      if (std::strcmp(entry->d_name, ".") != 0 && std::strcmp(entry->d_name, "..") != 0) visit(entry->d_name);
    }
  }
}

// Removes name (a file, a link or a folder tree) below the folder parent; no allocation.
void RemoveTreeAt(int parent, const char* name) {
  if (::unlinkat(parent, name, 0) == 0 || errno == ENOENT) return;
  const int fd = ::openat(parent, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  ForEachEntry(fd, [fd](const char* entry) { RemoveTreeAt(fd, entry); });
  ::close(fd);
  ::unlinkat(parent, name, AT_REMOVEDIR);
}

// Parks every other thread of the process and waits (up to a second) until they are parked.
void ParkOtherThreads() {
  const pid_t self = static_cast<pid_t>(::syscall(SYS_gettid));
  constexpr int kMaxThreads = 1024;
  pid_t signalled[kMaxThreads];
  int count = 0;
  // Threads started meanwhile show in the next listing; stop when a listing finds none new.
  for (bool found = true; found && count < kMaxThreads;) {
    found = false;
    const int tasks = ::open("/proc/self/task", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (tasks < 0) return;
    ForEachEntry(tasks, [&](const char* entry) {
      pid_t tid = 0;
      for (const char* c = entry; *c >= '0' && *c <= '9'; ++c) tid = tid * 10 + (*c - '0');
      if (tid <= 0 || tid == self || count >= kMaxThreads) return;
      for (int i = 0; i < count; ++i) {
        if (signalled[i] == tid) return;
      }
      if (::syscall(SYS_tgkill, ::getpid(), tid, ParkSignal()) == 0) {
        signalled[count++] = tid;
        found = true;
      }
    });
    ::close(tasks);
  }
  // A thread that ended between the listing and the signal, or blocks the signal, never parks.
  const struct timespec pause_time {0, 1000000};
  for (int waited = 0; parked_threads.load() < count && waited < 1000; ++waited) ::nanosleep(&pause_time, nullptr);
}

[[noreturn]] void WatchForSignals() {
  unsigned char byte = 0;
  while (::read(signal_pipe[0], &byte, 1) != 1) {
  }
  const int signal = byte;
  // Never released: the process ends below, and no commit may start once cleanup has begun.
  RegistryMutex().lock();
  ParkOtherThreads();
  for (const std::string& path : Registry()) RemoveTreeAt(AT_FDCWD, path.c_str());
  const char* message = signal == SIGINT    ? "lvba: stopped by SIGINT; outputs being written were removed\n"
                        : signal == SIGHUP ? "lvba: stopped by SIGHUP; outputs being written were removed\n"
                                           : "lvba: stopped by SIGTERM; outputs being written were removed\n";
  [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, message, std::strlen(message));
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
    struct sigaction park {};
    park.sa_handler = OnParkSignal;
    sigemptyset(&park.sa_mask);
    ::sigaction(ParkSignal(), &park, nullptr);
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
