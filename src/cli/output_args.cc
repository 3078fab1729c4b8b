#include "cli/output_args.h"

#include <CLI/CLI.hpp>

namespace lvba {

void AddOverwriteFlag(CLI::App* cmd, bool* overwrite) {
  cmd->add_flag("--overwrite", *overwrite,
                "replace --out even when it is not empty and not an earlier output of this command (never when it is "
                "or holds an input)");
}

std::vector<std::string> InputsOf(const Dataset& dataset, const std::vector<std::string>& files) {
  std::vector<std::string> inputs = DatasetInputPaths(dataset);
  for (const std::string& f : files) {
    if (!f.empty()) inputs.push_back(f);
  }
  return inputs;
}

}  // namespace lvba
