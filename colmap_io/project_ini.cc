#include "colmap_io/project_ini.h"

#include <filesystem>

#include "util/atomic_file.h"

namespace lvba {

void WriteProjectIni(const std::string& path, const ProjectPaths& paths) {
  namespace fs = std::filesystem;
  auto absolute = [](const std::string& p) { return fs::absolute(p).lexically_normal().string(); };
  AtomicFile file(path, false);
  std::ostream& s = file.stream();
  s << "log_to_stderr=true\n"
    << "log_level=2\n"
    << "database_path=" << absolute(paths.database_path) << "\n"
    << "image_path=" << absolute(paths.image_path) << "\n";
  if (!paths.import_path.empty()) s << "import_path=" << absolute(paths.import_path) << "\n";
  file.Commit();
}

}  // namespace lvba
