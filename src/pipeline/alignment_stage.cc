#include "pipeline/alignment_stage.h"

#include "dataset/frame_cache.h"
#include "pipeline/visual_stage.h"
#include "util/error.h"
#include "util/progress.h"
#include "visual/rig_shots.h"
#include "util/parallel_for.h"

namespace lvba {

MapAlignmentResult RunMapAlignment(const Dataset& dataset, const std::vector<Rigid3d>& world_from_lidar,
                                   const Rigid3d& correction, const std::vector<double>& exposures, double min_range,
                                   bool rigid_shots, const MapAlignmentOptions& options,
                                   std::vector<Rigid3d>* world_from_cam) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw OptionError(problem);
  const size_t n = dataset.camera_frames.size(), m = dataset.lidar_frames.size();
  std::vector<std::shared_ptr<const ImageRgb8>> images(n);
  std::vector<std::vector<Eigen::Vector3f>> scans(m);
  {
    Progress progress("alignment: read images and scans", n + m);
    ParallelFor(static_cast<long>(n + m), [&](long i) {
      if (i < static_cast<long>(n)) {
        images[i] = ReadCameraImage(dataset, i);
      } else {
        const size_t s = i - n;
        const std::shared_ptr<const ScanReadResult> scan = ReadLidarScan(dataset, s);
        for (const LidarPoint& p : scan->points) {
          if (p.Position().norm() >= min_range) scans[s].push_back((world_from_lidar[s] * p.Position()).cast<float>());
        }
      }
      progress.Tick();
    });
  }
  MapAlignmentInput input;
  input.exposures = exposures;
  for (size_t i = 0; i < n; ++i) {
    input.images.push_back(images[i].get());
    input.cameras.push_back(&dataset.CameraOf(i).camera);
  }
  // A scan is coloured by its nearest shot, that shot's images in rig order (as the judge does).
  input.scan_images = NearestShotImagesOfScans(dataset, std::vector<bool>(n, true));
  for (size_t s = 0; s < m; ++s) input.scans_world.push_back(&scans[s]);
  // cam_from_world of world_from_lidar * lidar_from_cam * D^-1 is D * (the LiDAR's prior).
  for (const Rigid3d& prior : LidarCameraPriors(dataset, world_from_lidar)) {
    input.prior_cam_from_world.push_back(correction * prior);
  }
  if (rigid_shots) {
    std::vector<uint32_t> shots, cameras;
    for (const CameraFrame& f : dataset.camera_frames) shots.push_back(f.shot), cameras.push_back(f.camera);
    input.groups = RigShotGroups(shots, cameras);
  }
  std::vector<Rigid3d> cam_from_world;
  for (const Rigid3d& pose : *world_from_cam) cam_from_world.push_back(pose.Inverse());
  MapAlignmentResult result = AlignToColouredMap(input, cam_from_world, options);
  for (size_t i = 0; i < n; ++i) (*world_from_cam)[i] = result.cam_from_world[i].Inverse();
  return result;
}

}  // namespace lvba
