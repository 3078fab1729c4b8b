#pragma once
// Runs independent commands as child processes, at most `jobs` at a time (the chunk jobs of a
// long recording). No shell: argv is passed as is (argv[0] a path). Each child's stdout and stderr
// go to its log file. A child gets SIGTERM when the parent dies, so an interrupted run leaves no
// orphans working on.

#include <string>
#include <vector>

namespace lvba {

struct ChildCommand {
  std::vector<std::string> argv;
  std::string log_path;
};

// Exit code per command (128 + signal when a child was killed). Throws IoError when a child cannot
// be started. `on_done(i, code)` is called as each finishes (progress).
std::vector<int> RunProcesses(const std::vector<ChildCommand>& commands, int jobs,
                              void (*on_done)(size_t index, int exit_code, void* context) = nullptr,
                              void* context = nullptr);

// This process's executable (/proc/self/exe), for re-invoking lvba on a chunk.
std::string SelfExecutable();

}  // namespace lvba
