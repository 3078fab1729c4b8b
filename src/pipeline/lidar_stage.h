#pragma once
// Stage 1 of the pipeline on a Dataset: read and filter the scans, run LiDAR BA, move the cameras
// with their LiDAR frames (eq. 1), and build the products the visual BA needs: plane points and
// the global visibility voxel map.

#include <memory>
#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "lidar/scan_io.h"
#include "lidar/lidar_ba.h"
#include "lidar/plane_points.h"
#include "lidar/visibility_map.h"

namespace lvba {

struct LidarStageOptions {
  LidarBAOptions ba;
  double plane_point_spacing = 0.1;  // metres between plane points
  double min_range = 1.0;            // points nearer the sensor (the vehicle itself) are dropped
  VisibilityMapOptions visibility;
  bool skip_ba = false;              // --skip-lidar-ba: keep the input LiDAR poses
  std::string Check() const;
};

struct LidarStageResult {
  std::vector<Rigid3d> world_from_lidar;  // per dataset LiDAR frame
  std::vector<Rigid3d> world_from_cam;    // per dataset camera frame, after eq. (1)
  LidarBAResult ba;
  std::vector<PlanePoint> plane_points;
  // Every kept (downsampled) scan point in the world frame at the optimised poses, per LiDAR
  // frame: the visual BA's occlusion test needs the surfaces that are not planes (trees, poles).
  std::vector<std::vector<Eigen::Vector3f>> scan_points_world;
  std::unique_ptr<VisibilityMap> visibility;
  size_t scan_points = 0, dropped_non_finite = 0;
  std::vector<std::string> warnings;
};

LidarStageResult RunLidarStage(const Dataset& dataset, const LidarStageOptions& options);

// A scan's points as the LiDAR BA takes them: within [min_range, max_range] of the sensor, then
// voxel-grid downsampled (ba.downsample).
std::vector<Eigen::Vector3d> FilteredScanPoints(const ScanReadResult& scan, const LidarStageOptions& options);

// `lvba lidar-ba`'s report.json (the LiDAR BA's figures, counts, warnings), written atomically.
void WriteLidarStageReport(const std::string& path, const Dataset& dataset, const LidarStageResult& r);

}  // namespace lvba
