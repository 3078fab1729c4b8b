#pragma once
// `lvba run` (also chunked), `lvba demo`, `lvba chunk-plan`, `lvba merge-chunks`, `lvba default-config`.

namespace CLI {
class App;
}

namespace lvba {

// `exit_code` (RunCommandLine's) becomes kExitDegraded when a run completed unrefined.
void AddRun(CLI::App* app, int* exit_code);
void AddDemo(CLI::App* app, int* exit_code);
void AddChunkPlan(CLI::App* app);
void AddMergeChunks(CLI::App* app, int* exit_code);
void AddHierarchyNode(CLI::App* app);
void AddDefaultConfig(CLI::App* app);

}  // namespace lvba
