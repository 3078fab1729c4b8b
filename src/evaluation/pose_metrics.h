#pragma once
// Pose and exposure errors against ground truth.
//   Camera pose error: translation = distance of the camera centres (m), rotation = angle of
//   R_est^-1 R_gt (deg). "raw" compares in the LiDAR world frame as given; "aligned" first applies
//   the rigid transform (no scale) that best maps the estimated cameras onto the true ones,
//   fitted (Umeyama) to each camera's centre and the tips of its three axes at 1 m, so the
//   alignment is defined even for a straight drive.
//   Exposure error: both estimated and true exposures divided by their first frame's value, then
//   |est - gt| / gt per frame (a fraction; 0.02 is 2 %).

#include <vector>

#include "geometry/rigid3.h"

namespace lvba {

struct ErrorStats {
  double median = 0, mean = 0, max = 0;
};
ErrorStats ComputeErrorStats(std::vector<double> values);

struct PoseErrors {
  ErrorStats translation_raw, rotation_raw_deg, translation_aligned, rotation_aligned_deg;
  std::vector<double> per_image_translation_raw, per_image_rotation_raw_deg;
};

// world_from_cam estimates and ground truth, same order and size (>= 1).
PoseErrors ComputePoseErrors(const std::vector<Rigid3d>& estimated, const std::vector<Rigid3d>& truth);

// The rigid gt_from_est that best aligns `estimated` onto `truth` as described above.
Rigid3d AlignCameras(const std::vector<Rigid3d>& estimated, const std::vector<Rigid3d>& truth);

ErrorStats ComputeExposureErrors(const std::vector<double>& estimated, const std::vector<double>& truth);

}  // namespace lvba
