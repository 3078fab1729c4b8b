#pragma once
// Reading and writing scan files: KITTI .bin (float32 x y z intensity), .pcd (ascii, binary,
// binary_compressed) and .ply (ascii, binary), with intensity when present. The format is chosen by
// the file extension. The readers are ours (lidar/point_cloud_formats.h), not PCL's.

#include <string>

#include "lidar/scan.h"

namespace lvba {

struct ScanReadResult {
  Scan points;
  // Points dropped because a coordinate was NaN or infinite (drivers write NaN for no return).
  size_t num_non_finite_dropped = 0;
};

// Throws IoError (missing/unreadable) or FormatError (wrong size, corrupt header, unknown
// extension), naming the file.
ScanReadResult ReadScan(const std::string& path);
// KITTI .bin layout, written atomically.
void WriteScanBin(const std::string& path, const Scan& scan);

// True when `path` has an extension ReadScan understands (.bin, .pcd, .ply; case-insensitive).
bool IsScanFile(const std::string& path);

}  // namespace lvba
