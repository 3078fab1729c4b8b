#pragma once
// A LiDAR frame's points as every stage should see them: read from the scan file and, when the
// frame carries its sweep motion, moved to the frame's reference time (lidar/sweep_deskew.h).

#include "dataset/dataset.h"
#include "lidar/scan_io.h"

namespace lvba {

ScanReadResult ReadFrameScan(const LidarFrame& frame);

}  // namespace lvba
