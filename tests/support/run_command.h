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
// A number from `colmap model_analyzer` output ("Points: 123"); -1 when the key is missing.
double ColmapAnalyzerValue(const std::string& output, const std::string& key);

}  // namespace lvba::testing
