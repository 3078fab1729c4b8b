#include "pipeline/visual_stage.h"

#include "geometry/timed_pose.h"
#include "dataset/frame_cache.h"
#include "util/error.h"
#include "util/nearest_in_time.h"
#include "util/progress.h"
#include "util/parallel_for.h"

namespace lvba {

namespace {

std::vector<TimedPose> LidarTrajectory(const Dataset& dataset, const std::vector<Rigid3d>& world_from_lidar) {
  std::vector<TimedPose> trajectory;
  for (size_t j = 0; j < dataset.lidar_frames.size(); ++j) {
    trajectory.push_back({dataset.lidar_frames[j].timestamp, world_from_lidar[j]});
  }
  return trajectory;
}

}  // namespace

VisualFrames LoadVisualFrames(const Dataset& dataset, const LidarStageResult& lidar, const VisualBAOptions& options) {
  const size_t n = dataset.camera_frames.size();
  VisualFrames frames;
  for (const CameraFrame& f : dataset.camera_frames) {
    frames.cameras.push_back(&dataset.rig.cameras.at(f.camera).camera);
    frames.shots.push_back(f.shot);
  }
  frames.pyramids.resize(n);
  frames.plane_points = &lidar.plane_points;
  frames.scan_points = &lidar.scan_points_world;
  frames.visibility = lidar.visibility.get();
  {
    Progress progress("visual: image pyramids", n);
    ParallelFor(static_cast<long>(n), [&](long i) {
      frames.pyramids[i] = ImagePyramid(*ReadCameraImage(dataset, i), options.pyramid_levels,
                                      options.image_blur_sigma);
      progress.Tick();
    });
  }
  const std::vector<TimedPose> trajectory = LidarTrajectory(dataset, lidar.world_from_lidar);
  for (const CameraFrame& frame : dataset.camera_frames) {
    frames.nearest_lidar.push_back(static_cast<uint32_t>(NearestPoseIndex(trajectory, frame.timestamp)));
  }
  return frames;
}

std::vector<Rigid3d> LidarCameraPriors(const Dataset& dataset, const std::vector<Rigid3d>& world_from_lidar) {
  const std::vector<TimedPose> trajectory = LidarTrajectory(dataset, world_from_lidar);
  std::vector<Rigid3d> priors;
  for (size_t i = 0; i < dataset.camera_frames.size(); ++i) {
    const double t = dataset.camera_frames[i].timestamp;
    priors.push_back((InterpolatePose(trajectory, t) * dataset.CameraOf(i).lidar_from_cam).Inverse());
  }
  return priors;
}

CameraCorrections RigCameraCorrections(const Rig& rig, const VisualBAResult& ba) {
  const Rigid3d& d = ba.prior_correction;
  CameraCorrections out;
  out.own.assign(rig.cameras.size(), d);
  out.without_d.assign(rig.cameras.size(), d);
  for (size_t k = 1; k < rig.cameras.size(); ++k) {
    auto e = ba.rig_corrections.find(rig.cameras[k].camera.camera_id);
    if (e == ba.rig_corrections.end()) continue;  // images free: each carries D in its own frame
    const Rigid3d cam_from_first = rig.cameras[k].lidar_from_cam.Inverse() * rig.cameras[0].lidar_from_cam;
    out.own[k] = e->second * cam_from_first * d * cam_from_first.Inverse();
    out.without_d[k] = out.own[k] * e->second.Inverse();
  }
  return out;
}

VisualStageResult RunVisualStage(const Dataset& dataset, const LidarStageResult& lidar, const VisualBAOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw OptionError(problem);
  const size_t n = dataset.camera_frames.size();
  const VisualFrames frames = LoadVisualFrames(dataset, lidar, options);
  const std::vector<Rigid3d> priors = LidarCameraPriors(dataset, lidar.world_from_lidar);
  std::vector<Rigid3d> initial(n);
  for (size_t i = 0; i < n; ++i) initial[i] = lidar.world_from_cam[i].Inverse();
  VisualStageResult result;
  result.ba = RunVisualBA(frames, initial, priors, options);
  for (size_t i = 0; i < n; ++i) {
    result.world_from_cam.push_back(result.ba.cam_from_world[i].Inverse());
    result.ba.scene.GetImage(static_cast<image_t>(i)).name = dataset.camera_frames[i].name;
  }
  result.exposures = result.ba.exposures;
  return result;
}

}  // namespace lvba
