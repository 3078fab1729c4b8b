#pragma once
// KITTI raw drives (".../2011_09_26/2011_09_26_drive_0009_sync", calib files one level up):
// rectified cameras (colour camera 2 by default; several make a rig), Velodyne scans, and OXTS poses as the KITTI devkit computes them
// (Mercator with the scale of the first latitude, R = Rz(yaw) Ry(pitch) Rx(roll), world = the first
// IMU pose). These GPS/INS poses are the "front-end" poses LVBA improves.

#include <string>
#include <vector>

#include "dataset/dataset.h"

namespace lvba {

// `cameras`: KITTI's camera numbers (0-3), the first the rig's reference. With several, image
// names are "image_0N/FILE.png" (unique relative to the drive folder).
Dataset ReadKittiRaw(const std::string& drive_dir, const std::vector<int>& cameras = {2});

// The devkit's OXTS -> world_from_imu (before re-anchoring at the first pose). Exposed for tests.
Rigid3d OxtsToWorldFromImu(double lat, double lon, double alt, double roll, double pitch, double yaw,
                           double mercator_scale);

// "2011-09-26 13:08:24.969505176" -> seconds since the epoch (UTC), nanoseconds kept.
double ParseKittiTimestamp(const std::string& text, const std::string& where);

}  // namespace lvba
