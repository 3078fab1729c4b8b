#pragma once
// Stage 2 of LVBA (paper Sec. II-C): photometric visual BA with the LiDAR prior, in COLMAP's shape.
//
//   VisualBAConfig            ~ colmap::BundleAdjustmentConfig: which images are in the problem,
//                             which poses and exposures are constant. The LiDAR map fixes the pose
//                             gauge (scene points are not parameters); the exposure gauge is the
//                             first image's eps = 1 (Appendix A, eq. 7).
//   PhotometricBundleAdjuster ~ colmap::BundleAdjuster: builds the problem (Ceres' or the direct
//                             normal-equation solver's, visual/direct_solver.h) from the
//                             reconstruction (images = poses + exposures; points3D = scene points,
//                             track[0] the reference frame, the rest targets), with PhotometricCost
//                             where COLMAP puts its reprojection cost, plus one pose-prior block per
//                             image (as COLMAP's pose-prior adjuster; a rigid rig: one per shot and
//                             a tie per other image, pose_prior.h's MakeRigTieCost), and solves
//                             with LM.
//   RunVisualBA               coarse to fine over the pyramid; at each level and outer iteration the
//                             scene points, visibility and reference colours are regenerated with
//                             the current poses.

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scene/reconstruction.h"
#include "visual/correction_evidence.h"
#include "visual/photometric_noise.h"
#include "visual/scene_points.h"
#include "visual/visual_ba_options.h"

namespace lvba {

struct VisualBAConfig {
  std::set<image_t> images;
  std::set<image_t> constant_poses;
  std::set<image_t> constant_exposures;
  // Also compute the covariances of D and of the rig corrections E after the solve (one more
  // factorisation each: the last solve only).
  bool correction_covariance = false;
  // What the problem is built from besides the reconstruction (COLMAP keeps its observations in
  // the reconstruction; ours are image pyramids): the frames and the pyramid level solved, each
  // image's LiDAR prior (cam_from_world, indexed by image id) and the correction D they start from
  // (pose_prior.h). The report returns D at the solution.
  const VisualFrames* frames = nullptr;
  int level = 0;
  std::vector<Rigid3d> priors;
  Rigid3d prior_correction;
  // A rigid rig's follower cameras' corrections E (pose_prior.h's MakeRigTieCost) to start from.
  std::map<camera_t, Rigid3d> rig_corrections;

  // Empty when the config can build a problem over `reconstruction`, else what is missing.
  std::string Check(const Reconstruction& reconstruction) const;
};

struct AdjusterReport {
  PhotometricNoise noise;  // the sigma the photometric residuals were divided by, and its parts
  double initial_cost = 0, final_cost = 0;
  int iterations = 0;
  size_t residual_blocks = 0, outlier_blocks = 0;
  std::vector<size_t> blocks_per_image;  // indexed by image id (size: the largest id + 1)
  // Of D's tangent (rotation rad, translation m; pose_manifold.h) at the solution, when D was
  // estimated and the config asked for it: the data's evidence for the common correction.
  std::optional<Eigen::Matrix<double, 6, 6>> correction_covariance;
  Rigid3d prior_correction;  // D at the solution
  std::map<camera_t, Rigid3d> rig_corrections;  // E per follower camera at the solution
  // Of each E's tangent, when the config asked for the covariances (as correction_covariance).
  std::map<camera_t, Eigen::Matrix<double, 6, 6>> rig_correction_covariances;
};

class PhotometricBundleAdjuster {
 public:
  PhotometricBundleAdjuster(const VisualBAOptions& options, const VisualBAConfig& config)
      : options_(options), config_(config) {}
  // Images are ids 0..n-1 matching config.frames' pyramids. Writes the solved poses, exposures
  // and point errors into the reconstruction. Throws std::invalid_argument when options or
  // config do not hold (their Check()).
  AdjusterReport Solve(Reconstruction* reconstruction) const;

 private:
  template <typename Backend>
  AdjusterReport SolveWith(Reconstruction* reconstruction) const;

  VisualBAOptions options_;
  VisualBAConfig config_;
};

struct VisualBAResult {
  std::vector<Rigid3d> cam_from_world;  // per frame
  std::vector<double> exposures;        // per frame, first = 1
  // Estimated D = cam_from_cam' of the priors: lidar_from_cam' = lidar_from_cam * D^-1.
  Rigid3d prior_correction;
  // A rigid rig's corrections E of its follower cameras (cam_from_cam' relative to the shot's
  // leader through their calibration; pose_prior.h's MakeRigTieCost).
  std::map<camera_t, Rigid3d> rig_corrections;
  // Each E as solved and how much of it was kept, tested as D is (extrinsic_min_chi2 on its
  // rotation); a held E leaves its camera's images following their leaders through the
  // calibration alone.
  std::map<camera_t, CorrectionEvidence> rig_correction_evidence;
  Reconstruction scene;                 // the last level's scene points as points3D
  size_t local_points = 0, global_points = 0, residual_blocks = 0;
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  PhotometricNoise noise;                // of the last solve (full resolution)
  // D as solved, its covariance from the last solve (AdjusterReport) and how much of it was kept
  // (prior_correction is the kept part); empty when D was not estimated.
  std::optional<CorrectionEvidence> correction_evidence;
  std::vector<uint32_t> flagged_frames;  // kept their input pose (guard)
  // Set when no frame could be refined (no scene points: textureless images or no plane points):
  // every pose is the input pose and the run is degraded.
  std::string nothing_to_optimise;
  std::vector<std::string> warnings;
};

// `initial` and `priors`: cam_from_world per frame. Exposures start at 1. Throws
// std::invalid_argument when the options do not pass Check() or the sizes differ.
VisualBAResult RunVisualBA(const VisualFrames& frames, const std::vector<Rigid3d>& initial,
                           const std::vector<Rigid3d>& priors, const VisualBAOptions& options);

// Scene points as COLMAP points3D: one image per frame (id = frame index, camera `cameras[i]`,
// one model camera per camera id), each observation a 2D point at the projection (level 0), track
// = reference first, then targets.
Reconstruction ScenePointsToReconstruction(const std::vector<ScenePoint>& points, const std::vector<const Camera*>& cameras,
                                           const std::vector<Rigid3d>& cam_from_world, const std::vector<double>& exposures,
                                           const std::vector<std::string>& names);

}  // namespace lvba
