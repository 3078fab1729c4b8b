#include "util/process_pool.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <map>

#include "util/error.h"

namespace lvba {

namespace {

// fork + exec rather than posix_spawn: the child asks for SIGTERM when its parent dies, so a
// killed `lvba run --chunk` takes its chunk jobs with it. Between fork and exec only
// async-signal-safe calls (the parent has OpenMP threads).
pid_t Spawn(const ChildCommand& command) {
  std::vector<char*> argv;
  for (const std::string& a : command.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const int log = ::open(command.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log < 0) throw IoError(command.log_path + ": cannot create (" + std::strerror(errno) + ")");
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(128 + SIGTERM);  // the parent died before prctl
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(log);
  if (pid < 0) throw IoError(command.argv[0] + ": cannot start (" + std::strerror(errno) + ")");
  return pid;
}

}  // namespace

std::vector<int> RunProcesses(const std::vector<ChildCommand>& commands, int jobs,
                              void (*on_done)(size_t, int, void*), void* context) {
  std::vector<int> codes(commands.size(), -1);
  std::map<pid_t, size_t> running;
  size_t next = 0;
  while (next < commands.size() || !running.empty()) {
    while (next < commands.size() && static_cast<int>(running.size()) < std::max(1, jobs)) {
      running[Spawn(commands[next])] = next;
      ++next;
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw IoError(std::string("waiting for chunk jobs: ") + std::strerror(errno));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const size_t index = it->second;
    running.erase(it);
    codes[index] = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (on_done != nullptr) on_done(index, codes[index], context);
  }
  return codes;
}

std::string SelfExecutable() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw IoError("cannot find this program's executable (/proc/self/exe): " + ec.message());
  return self.string();
}

}  // namespace lvba
