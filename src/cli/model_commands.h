#pragma once
// Model tools the comparison scripts use: `lvba model-from-poses` (the dataset's input poses as a
// COLMAP model, image ids from a COLMAP database) and `lvba align-model` (a model moved by the
// similarity that best fits its camera centres to the dataset's input poses).

namespace CLI {
class App;
}

namespace lvba {

void AddModelFromPoses(CLI::App* app);
void AddAlignModel(CLI::App* app);

}  // namespace lvba
