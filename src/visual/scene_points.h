#pragma once
// Scene points and their visibility (paper Sec. II-C-1 to II-C-3):
//   local scene points: per camera frame, LiDAR plane points captured near it are projected into a
//   grid; those seen head-on enough (eq. 2) and not hidden behind nearer plane points compete per
//   cell by a Difference-of-Gaussians score; the best above the threshold becomes a scene point with
//   that frame as its reference. Textureless cells give none.
//   local visibility: frames in a window around the reference that pass eq. (3).
//   global scene points: per voxel of the visibility map, the local point with the best
//   s = |n^T (p - t_r)| / |p - t_r|^2 (eq. 4); its candidate targets are the frames the voxel lists,
//   filtered by eq. (3).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"
#include "image/image_pyramid.h"
#include "lidar/plane_points.h"
#include "lidar/visibility_map.h"
#include "scene/camera.h"
#include "visual/photometric_cost.h"
#include "visual/visual_ba_options.h"

namespace lvba {

struct ScenePoint {
  Eigen::Vector3d point, normal;
  uint32_t reference = 0;
  std::vector<uint32_t> targets;
  bool global = false;
  double dog_score = 0;
};

struct VisualFrames {
  std::vector<const Camera*> cameras;          // per camera frame: the rig camera that took it
  // Per camera frame: its rig shot. The local visibility window counts shots, so a rig's other
  // cameras at the same and nearby shots are targets.
  std::vector<uint32_t> shots;
  std::vector<ImagePyramid> pyramids;          // per camera frame
  std::vector<uint32_t> nearest_lidar;         // per camera frame
  const std::vector<PlanePoint>* plane_points = nullptr;
  // All scan points (world frame) per LiDAR frame, for occlusion only; may be null (then only the
  // plane points occlude).
  const std::vector<std::vector<Eigen::Vector3f>>* scan_points = nullptr;
  const VisibilityMap* visibility = nullptr;   // may be null (then no global points)

  const Camera& CameraOf(uint32_t frame) const { return *cameras[frame]; }
};

// The reference patch of a scene point at `level` for the given reference pose (colours sampled now).
bool MakeReferencePatch(const ScenePoint& sp, const Rigid3d& ref_from_world, const VisualFrames& frames, int level,
                        int patch_size, ReferencePatch* patch);

// NCC over all pixels and channels between the reference colours and the target samples.
double PatchNcc(const ReferencePatch& patch, const Rigid3d& ref_from_world, const Rigid3d& target_from_world,
                const VisualFrames& frames, uint32_t target, int level);

std::vector<ScenePoint> GenerateScenePoints(const VisualFrames& frames, const std::vector<Rigid3d>& cam_from_world,
                                            int level, const VisualBAOptions& options);

}  // namespace lvba
