#pragma once
// `lvba export-colmap-pcd` and `lvba import-colmap-pcd`.

namespace CLI {
class App;
}

namespace lvba {

void AddExportColmapPcd(CLI::App* app);
void AddImportColmapPcd(CLI::App* app);

}  // namespace lvba
