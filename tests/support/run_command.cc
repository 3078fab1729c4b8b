#include "support/run_command.h"

#include <regex>

#include <sys/wait.h>

#include <array>
#include <cstdio>

namespace lvba::testing {

CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

bool ColmapAvailable() { return RunCommand("command -v colmap").exit_code == 0; }

double ColmapAnalyzerValue(const std::string& output, const std::string& key) {
  const std::regex re(key + ":\\s*([0-9.eE+-]+)");
  std::smatch m;
  if (!std::regex_search(output, m, re)) return -1;
  return std::stod(m[1]);
}

CommandResult SimulateAndRun(const std::string& lvba, const std::string& dir, const std::string& simulate_args,
                             const std::string& run_args) {
  const CommandResult sim = RunCommand(lvba + " simulate --out " + dir + "/sim " + simulate_args);
  if (sim.exit_code != 0) return {sim.exit_code, "simulate failed: " + sim.output};
  return RunCommand(lvba + " run --dataset " + dir + "/sim " + run_args + " --out " + dir + "/out");
}

}  // namespace lvba::testing
