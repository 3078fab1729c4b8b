#pragma once
// Every threshold of the visual BA (paper Sec. II-C), with its default and meaning.

#include <string>

namespace ceres {
class LossFunction;
}

namespace lvba {

enum class LossFunctionType { kTrivial, kHuber, kCauchy };
// kDirect: LM on normal equations summed per image pair, no stored Jacobian
// (visual/direct_solver.h); kCeres: the same problem in Ceres (sparse normal Cholesky).
enum class VisualSolverType { kDirect, kCeres };
// "direct", "ceres" (the config's names); false for any other name.
bool VisualSolverTypeFromName(const std::string& name, VisualSolverType* type);
std::string VisualSolverTypeName(VisualSolverType type);
// "none", "huber", "cauchy" (the config's names); false for any other name.
bool LossFunctionTypeFromName(const std::string& name, LossFunctionType* type);
std::string LossFunctionTypeName(LossFunctionType type);

struct VisualBAOptions {
  int pyramid_levels = 3;          // coarse-to-fine levels (II-C-5); level 0 is full resolution
  int outer_iterations = 2;        // per level: regenerate scene points, visibility, reference colours
  int max_lm_iterations = 40;      // per outer iteration
  // LM stops when a step lowers the cost by less than this fraction of it. On the KITTI sample
  // (51 frames) 1e-7 / 1e-6 / 1e-5 take 243 / 165 / 116 LM steps for 17.600 / 17.614 / 17.596 dB;
  // on a simulated street (seed 5) 1e-5 leaves the median rotation error at 0.105 deg, 1e-6 at
  // 0.097 deg (BENCHMARKS.md).
  double function_tolerance = 1e-6;
  // Both reach the same optimum; direct is several times faster and smaller.
  VisualSolverType solver = VisualSolverType::kDirect;
  // Gaussian blur (pixels of each level) of the pyramid images: without it bilinear interpolation
  // of sharp texture biases sub-pixel alignment (measured: ~1 px at full resolution).
  double image_blur_sigma = 1.0;
  int patch_size = 5;              // N: patches are N x N pixels of the current level (odd)
  int grid_cell = 16;              // scene point grid cell, pixels of the current level (II-C-1)
  double min_dog_score = 1.0;      // DoG magnitude (8-bit levels) below which a cell gives no point
  int lidar_window = 2;            // plane points from LiDAR frames within +-2 of the camera's nearest
  // A patch's outline must have LiDAR plane points (same plane) within this distance (m): no
  // patches half on sky or round a corner. About twice the plane point spacing.
  double support_radius = 0.25;
  double alpha0 = 0.3;             // eq. (2): |n^T (p - t_C)| / |p - t_C| for reference frames
  double alpha1 = 0.5;             // eq. (3): |d^T z_C| (view direction vs optical axis)
  double alpha2 = 0.3;             // eq. (3): |d^T n| (view direction vs surface normal)
  double alpha3 = 0.5;             // eq. (3): NCC of reference and warped target patch
  int window = 3;                  // local visibility: targets within +-3 frames (II-C-2)
  // A rig: the other cameras' images are targets within +-this many shots (the reference camera's
  // own within +-window). The whole window by default: on KITTI's colour pair the other camera's
  // farther views carry most of what the rig adds (1 instead of 3: 2.0x instead of 2.5x the
  // one-camera run's time, camera 2 -0.21 dB; BENCHMARKS.md, camera rigs).
  int rig_window = 3;
  bool global_points = true;       // II-C-3; --no-global-points is the paper's "w/o GSP"
  bool estimate_exposure = true;   // Appendix A; --no-exposure is "w/o RET" (all eps = 1)
  // The photometric residuals are divided by a standard deviation so that they and the pose
  // priors are both in units of their uncertainty. Measured (default): from the residuals at the
  // start of each solve, their spread times the square root of their redundancy within a patch
  // (visual/photometric_noise.h). On the KITTI sample it comes out at 36 levels where the image
  // noise is about 2: a patch's residuals are mostly one shared model error, and counting them
  // as independent let the photometric term overrule every pose prior (docs/method.md, Visual
  // BA). Otherwise photometric_sigma (8-bit levels) is used as given.
  bool measure_photometric_noise = true;
  double photometric_sigma = 2.0;
  // Robust loss on each patch's squared residual norm (config: huber | cauchy | none).
  LossFunctionType loss = LossFunctionType::kHuber;
  double loss_scale = 3.0;         // in residual spreads per residual (scaled by the patch's residual count)
  double outlier_factor = 3.0;     // blocks with RMS above this times the median are dropped
  // Pose prior towards world_from_lidar' * lidar_from_cam (COLMAP's pose-prior adjuster shape):
  // keeps the nearly unobservable directions (a common roll on a straight drive) from creeping.
  double prior_rotation_deg = 0.2;
  double prior_translation_m = 0.02;
  // One rigid correction D shared by all priors (pose_prior.h) absorbs an error of
  // lidar_from_cam; its own prior is the extrinsic's calibration uncertainty. Rotation errors of
  // a degree are common and photometrically well observed. The translation is held by default:
  // measured on five simulated streets, the photometric optimum of a common camera shift against
  // the LiDAR map sits 1-14 cm from the truth (blur and patch-edge biases, docs/method.md, Visual BA), so
  // it is no evidence to move a calibrated extrinsic by. Raise it to refine the translation.
  bool estimate_extrinsic_correction = true;
  // A rig of several cameras: true keeps each shot's images at the relative poses of their LiDAR
  // priors (the calibrated extrinsics, for cameras that fire together), so a shot has one pose
  // and every camera's patches move it; false frees every image. Free by default, measured: on
  // the simulator the two agree (rigid 0.35 cm, free 0.33 cm median error), but on KITTI's colour
  // pair the rigid solve turns every shot by a common 1 deg (8 shots: 17.53 dB against the LiDAR
  // BA's 18.54; all 51: camera 2 -0.06 dB against one camera), while free images gain (18.73;
  // +0.02 dB) at a baseline spread of 15-38 mm. Why the rigid problem drifts there is open
  // (docs/method.md, camera rigs).
  bool rig_rigid = false;
  double extrinsic_prior_deg = 3.0;
  double extrinsic_prior_m = 0.0002;
  // D is kept only when the data ask for it: its rotation's squared Mahalanobis distance from
  // identity (3 dof, covariance from the final solve) must reach this, else every camera is
  // turned back by D^-1 and D reported as held. 11.34 is chi-square's 99 % point: a correction
  // that small is what noise in the per-frame deviations makes. 0 keeps D always.
  double extrinsic_min_chi2 = 11.34;
  // The per-frame deviations from the corrected priors D * P_i are kept zero-mean over each run
  // of `common_offset_window` consecutive frames (0: all frames), to this sigma: the cameras as a
  // whole follow D and the LiDAR map, and the per-frame priors only let them move relative to
  // each other (and to the LiDAR trajectory's local errors).
  double common_offset_prior_m = 0.0002;
  int common_offset_window = 10;
  // Guards: a frame moving farther than this, or keeping fewer residual blocks, keeps its input.
  double max_pose_change_m = 0.5, max_pose_change_deg = 5.0;
  int min_residuals_per_frame = 10;

  std::string Check() const;

  // The loss of one patch block of `residuals` residuals whose spread is `spread_in_sigmas` in
  // units of the sigma they are divided by (1 for a fixed sigma, 1 / sqrt(redundancy) for a
  // measured one, visual/photometric_noise.h). Null for kTrivial; the caller owns it.
  ceres::LossFunction* CreateLossFunction(int residuals, double spread_in_sigmas) const;
};

}  // namespace lvba
