#pragma once
// COLMAP project file (project.ini): the options COLMAP's OptionManager reads with
// --project_path. We write the paths a user needs so `colmap gui --project_path project.ini`
// opens our database and images, and `import_path` so the GUI also loads our sparse model.
// Paths are written absolute: COLMAP resolves them against its working directory, not the file.

#include <string>

namespace lvba {

struct ProjectPaths {
  std::string database_path;
  std::string image_path;
  // Sparse model folder loaded by the GUI at start-up; empty leaves it out.
  std::string import_path;
};

void WriteProjectIni(const std::string& path, const ProjectPaths& paths);

}  // namespace lvba
