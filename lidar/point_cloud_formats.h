#pragma once
// Our own strict readers for PCL's .pcd (DATA ascii, binary, binary_compressed) and .ply (ascii,
// binary little/big endian) point clouds. PCL's readers crash on some malformed files, and scans
// come from users' recorders: every field, count and size here is checked against the file.

#include <string>

#include "lidar/scan_io.h"

namespace lvba {

ScanReadResult ReadPcd(const std::string& path);
ScanReadResult ReadPly(const std::string& path);

}  // namespace lvba
