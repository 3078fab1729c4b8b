#pragma once
// Runs a shell command for interop tests (the real `colmap` binary) and captures its output.

#include <string>

namespace lvba::testing {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

CommandResult RunCommand(const std::string& command);
// `LVBA simulate SIMULATE_ARGS --out DIR/sim`, then `LVBA run --dataset DIR/sim RUN_ARGS --out
// DIR/out`: the set-up of the suites that judge one whole run. A failed simulation is returned as
// the result (its exit code and output), so the tests' exit-code check reports it.
CommandResult SimulateAndRun(const std::string& lvba, const std::string& dir, const std::string& simulate_args,
                             const std::string& run_args);
// True when `colmap` is on PATH (scripts/setup.sh installs it).
bool ColmapAvailable();
// A number from `colmap model_analyzer` output ("Points: 123"); -1 when the key is missing.
double ColmapAnalyzerValue(const std::string& output, const std::string& key);

}  // namespace lvba::testing
