#pragma once
// The YAML form of RunOptions. Every option is one documented key (`visual.alpha3`, ...), listed
// by ConfigKeys(); `lvba run --print-config` prints them all with their defaults, and that output
// is itself a valid config. Unknown keys are errors that name the file, the line and the nearest
// valid key, because a misspelt threshold silently left at its default is the worst kind of bug.

#include <string>
#include <variant>
#include <vector>

#include "pipeline/run_options.h"

namespace lvba {

struct ConfigKey {
  std::string key;   // "section.name"
  std::string help;  // meaning and unit
  std::variant<double*, int*, bool*, std::string*, std::vector<double>*, LossFunctionType*, VisualSolverType*, RenderMode*>
      value;
};

// The keys of `options`, pointing into it (so the list reads and writes that struct).
std::vector<ConfigKey> ConfigKeys(RunOptions* options);

// Applies the keys of a YAML file to `options`. Throws FormatError naming the file, the line and
// the key for unknown keys (with the nearest known one), wrong types and YAML syntax errors, and
// OptionError for values the options' Check() rejects.
void ApplyConfigFile(const std::string& path, RunOptions* options);

// YAML of every key with its value in `options` and its help as a comment.
std::string ConfigToYaml(const RunOptions& options);

// The known key closest to `key` by edit distance (for "did you mean").
std::string NearestConfigKey(const std::string& key);

}  // namespace lvba
