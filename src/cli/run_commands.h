#pragma once
// `lvba run` (also chunked), `lvba demo`, `lvba chunk-plan`, `lvba merge-chunks`, `lvba default-config`.

namespace CLI {
class App;
}

namespace lvba {

void AddRun(CLI::App* app);
void AddDemo(CLI::App* app);
void AddChunkPlan(CLI::App* app);
void AddMergeChunks(CLI::App* app);
void AddDefaultConfig(CLI::App* app);

}  // namespace lvba
