#pragma once
// Runs a shell command for interop tests (the real `colmap` binary) and captures its output.

#include <string>

namespace lvba::testing {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

CommandResult RunCommand(const std::string& command);
// True when `colmap` is on PATH (scripts/setup.sh installs it).
bool ColmapAvailable();

}  // namespace lvba::testing
