#include "support/data_dir.h"

#include <cstdlib>

namespace lvba::testing {

std::string DataDir() {
  const char* env = std::getenv("LVBA_DATA_DIR");
  if (env != nullptr && *env != '\0') return env;
  return LVBA_DEFAULT_DATA_DIR;
}

std::string KittiRawDrive() { return DataDir() + "/kitti_raw/2011_09_26/2011_09_26_drive_0009_sync"; }

}  // namespace lvba::testing
