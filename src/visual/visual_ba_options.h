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
  // own within +-window); 0: the same shot's only. Measured on KITTI's colour pair, rigid, with
  // the map alignment (BENCHMARKS.md, camera rigs): all 51 shots 16.175 / 16.185 / 16.171 dB at
  // 0 / 1 / 3, in 115.6 / 118.5 / ~150 s; 8 shots camera 2 19.290 / 19.027 / 19.130 (alone 19.28).
  int rig_window = 0;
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
  // priors (the calibrated extrinsics, for cameras that fire together) times each camera's rig
  // correction E (MakeRigTieCost), so a shot has one pose that every camera's patches move and
  // the baseline is the same in every shot; false frees every image (each with its own prior).
  // Measured on KITTI's colour pair (BENCHMARKS.md, camera rigs): without E the rigid solve
  // turned every shot by a common 1 deg (8 shots: 17.53 dB against the free images' 18.73); a
  // 0.05 deg relative rotation of camera 3 found by E removes it (18.72), and on all 51 shots the
  // rigid rig scores as the free images did (16.171 against 16.18) at a baseline spread of 0.4 mm
  // instead of 25 mm.
  bool rig_rigid = true;
  // A rigid rig's relative calibration: each follower camera's correction E has this prior
  // towards identity. The rotation is the camera's relative calibration uncertainty. The
  // translation is held unless raised, as D's: measured on KITTI, a free E moves camera 3 8 mm
  // along the baseline, the direction the colorize-and-render judge disagrees with (it prefers
  // 14 mm the other way at the LiDAR BA's poses), for -0.17 dB.
  double rig_prior_deg = 1.0;
  double rig_prior_m = 1e-5;
  // How rigidly a shot's images follow its leader (MakeRigTieCost's sigmas): far below what the
  // photometric term resolves (a pixel at 10 m is ~1.4 cm and 0.08 deg on KITTI), soft enough to
  // keep the normal equations well conditioned.
  double rig_tie_deg = 0.001;
  double rig_tie_m = 0.0001;
  double extrinsic_prior_deg = 3.0;
  double extrinsic_prior_m = 0.0002;
  // D is kept only when the data ask for it: its rotation's squared Mahalanobis distance from
  // identity (3 dof, covariance from the final solve) must reach this, else every camera is
  // turned back by D^-1 and D reported as held. 11.34 is chi-square's 99 % point: a correction
  // that small is what noise in the per-frame deviations makes. 0 keeps D always.
  double extrinsic_min_chi2 = 11.34;
  // Above the threshold, true keeps the fraction 1 - extrinsic_min_chi2 / chi2 of the estimate
  // (zero at the threshold, one in the limit); false keeps all of it. A hard test flips at its
  // threshold: two runs whose chi-squares straddle it end a whole D apart (KITTI: 12.7 kept and
  // 10.5 held from a bad start, 0.09 deg per frame). The fraction is continuous in the evidence.
  bool extrinsic_shrink = true;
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
