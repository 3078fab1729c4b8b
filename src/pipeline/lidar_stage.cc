#include "pipeline/lidar_stage.h"

#include "lidar/camera_pose_update.h"
#include "dataset/frame_cache.h"
#include <nlohmann/json.hpp>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/progress.h"
#include "util/parallel_for.h"

namespace lvba {

std::string LidarStageOptions::Check() const {
  const std::string ba_problem = ba.Check();
  if (!ba_problem.empty()) return ba_problem;
  if (!(plane_point_spacing > 0)) return "plane_point_spacing must be positive";
  if (!(min_range >= 0 && min_range < ba.max_range)) return "min_range must be in [0, max_range)";
  return visibility.Check();
}

std::vector<Eigen::Vector3d> FilteredScanPoints(const ScanReadResult& scan, const LidarStageOptions& options) {
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(scan.points.size());
  for (const LidarPoint& p : scan.points) {
    const double r = p.Position().norm();
    if (r >= options.min_range && r <= options.ba.max_range) kept.push_back(p.Position());
  }
  return options.ba.downsample > 0 ? DownsampleVoxelGrid(kept, options.ba.downsample) : kept;
}

LidarStageResult RunLidarStage(const Dataset& dataset, const LidarStageOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw OptionError(problem);
  LidarStageResult result;
  const size_t m = dataset.lidar_frames.size();
  std::vector<std::vector<Eigen::Vector3d>> scans(m);
  std::vector<size_t> counts(m, 0), dropped(m, 0);
  {
    Progress progress("lidar: read scans", m);
    ParallelFor(static_cast<long>(m), [&](long j) {
      const std::shared_ptr<const ScanReadResult> scan = ReadLidarScan(dataset, j);
      counts[j] = scan->points.size();
      dropped[j] = scan->num_non_finite_dropped;
      scans[j] = FilteredScanPoints(*scan, options);
      progress.Tick();
    });
  }
  for (size_t j = 0; j < m; ++j) {
    result.scan_points += counts[j];
    result.dropped_non_finite += dropped[j];
    if (scans[j].empty()) result.warnings.push_back(dataset.lidar_frames[j].scan_path + ": no usable points in range");
  }
  if (result.dropped_non_finite > 0) {
    result.warnings.push_back(std::to_string(result.dropped_non_finite) + " non-finite scan points dropped");
  }
  std::vector<Rigid3d> before;
  for (const LidarFrame& f : dataset.lidar_frames) before.push_back(f.world_from_lidar);
  if (options.skip_ba || m < 2) {
    result.world_from_lidar = before;
    result.ba.world_from_scan = before;
    // Still voxelise once: the plane points come from the (unchanged) poses.
    PlaneVoxelOptions vo = options.ba.voxels;
    result.plane_points = ExtractPlanePoints(BuildPlaneVoxels(scans, before, vo), scans, before, options.plane_point_spacing);
  } else {
    result.ba = RunLidarBA(scans, before, options.ba);
    result.world_from_lidar = result.ba.world_from_scan;
    PlaneVoxelOptions vo = options.ba.voxels;
    result.plane_points = ExtractPlanePoints(BuildPlaneVoxels(scans, result.world_from_lidar, vo), scans,
                                             result.world_from_lidar, options.plane_point_spacing);
    for (const std::string& w : result.ba.warnings) result.warnings.push_back(w);
  }
  result.scan_points_world.resize(m);
  for (size_t j = 0; j < m; ++j) {
    result.scan_points_world[j].reserve(scans[j].size());
    for (const Eigen::Vector3d& x : scans[j]) result.scan_points_world[j].push_back((result.world_from_lidar[j] * x).cast<float>());
  }
  std::vector<double> camera_times, lidar_times;
  std::vector<Rigid3d> cams;
  for (const CameraFrame& f : dataset.camera_frames) camera_times.push_back(f.timestamp), cams.push_back(f.world_from_cam);
  for (const LidarFrame& f : dataset.lidar_frames) lidar_times.push_back(f.timestamp);
  result.world_from_cam = UpdateCameraPoses(camera_times, cams, lidar_times, before, result.world_from_lidar);
  result.visibility = std::make_unique<VisibilityMap>(scans, result.world_from_lidar, lidar_times, camera_times, options.visibility,
                                                      RigShotsOfFrames(dataset));
  return result;
}

void WriteLidarStageReport(const std::string& path, const Dataset& dataset, const LidarStageResult& r) {
  const nlohmann::json report = {
      {"lidar_ba",
       {{"optimised", r.ba.optimised},
        {"plane_voxels", r.ba.plane_voxels},
        {"plane_point_fraction", r.ba.plane_point_fraction},
        {"cost_before", r.ba.initial_cost},
        {"cost_after", r.ba.final_cost},
        {"thickness_before_m", r.ba.initial_thickness},
        {"thickness_after_m", r.ba.final_thickness},
        {"lm_iterations", r.ba.lm_iterations},
        {"fixed_scans", r.ba.fixed_scans}}},
      {"counts",
       {{"scans", dataset.lidar_frames.size()},
        {"scan_points", r.scan_points},
        {"plane_points", r.plane_points.size()},
        {"visibility_voxels", r.visibility->NumVoxels()}}},
      {"warnings", r.warnings}};
  AtomicFile file(path, false);
  file.stream() << report.dump(2) << "\n";
  file.Commit();
}

}  // namespace lvba
