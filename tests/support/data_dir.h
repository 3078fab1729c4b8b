#pragma once
// Where real data lives: $LVBA_DATA_DIR, else ../shared/data beside the source tree.

#include <string>

namespace lvba::testing {

std::string DataDir();
// DataDir() + "/kitti_raw/2011_09_26/2011_09_26_drive_0009_sync".
std::string KittiRawDrive();

}  // namespace lvba::testing
