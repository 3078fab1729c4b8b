#pragma once
// --overwrite and the inputs an output may never replace, shared by every command that writes a
// folder (util/output_folder.h says what OUT may be).

#include <string>
#include <vector>

#include "dataset/dataset.h"

namespace CLI {
class App;
}

namespace lvba {

void AddOverwriteFlag(CLI::App* cmd, bool* overwrite);

// The dataset's inputs (DatasetInputPaths) and the other files the command reads; empty names
// (options not given) are dropped.
std::vector<std::string> InputsOf(const Dataset& dataset, const std::vector<std::string>& files = {});

}  // namespace lvba
