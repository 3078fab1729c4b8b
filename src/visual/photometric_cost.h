#pragma once
// The photometric cost of one scene point between its reference and one target frame (paper
// eq. 5-8, Appendix A):
//   r_i = w * (I_t(u_t^(i)) / eps_t - C_i / eps_r),   w = (1 / eps_r^2 + 1 / eps_t^2)^(-1/2),
// for each pixel i of an N x N reference patch and each RGB channel. u_t^(i) is the reference pixel
// carried onto the target by the scene point's plane (p, n): the ray of the reference pixel meets
// the plane, the hit projects into the target; for a pinhole camera this is exactly the paper's
// homography H = K R_t^-1 [n^T (p - t_r) E + (t_r - t_t) n^T] R_r K^-1 (PlaneHomography below).
//
// The covariance weight w is the one eq. (9)-(10) of the appendix derive from the noise model
// (sigma^2 (1/eps_r^2 + 1/eps_t^2)); the main text prints 1/(eps_r^2 + eps_t^2) instead. Without
// any weight the cost falls towards zero as all exposures grow, the wrong optimum the appendix
// warns about; a test shows it.
//
// Reference colours C_i are held fixed within one LM run and resampled at the next outer iteration:
// measured on KITTI, a reference patch resampled as the reference pose moves is not minimal at the
// true poses (patches slide to smoother pixels); fixed colours are.

#include <ceres/cost_function.h>

#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"
#include "image/image_pyramid.h"
#include "scene/camera.h"

namespace lvba {

struct ReferencePatch {
  std::vector<Eigen::Vector3d> rays;        // reference-camera rays (x, y, 1), one per patch pixel
  std::vector<Eigen::Vector3d> colors;      // fixed reference RGB per patch pixel
  Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::UnitZ();  // plane, world
};

// Reference pixel ray -> target pixel at pyramid `level` through the plane, for one pose pair.
// Optional tangent Jacobians (2 x 6) with respect to the left perturbations of the two
// cam_from_world poses. With the reference ray x, the plane hit in the target frame is
//   X_t = b + (k / (w . x)) Q x,   Q = R_t R_r^T, w = R_r n, b = target centre term, k = n . (p - c_r),
// so everything but a 3 x 3 product and a division per pixel is computed once per pose pair.
class PatchWarp {
 public:
  // One reference ray carried onto the target, with what its Jacobians are built from.
  struct Pixel {
    Eigen::Vector2d pixel;                // target pixel at the level
    Eigen::Matrix<double, 2, 3> d_proj;   // d pixel / d X_t (set when asked for)
    Eigen::Vector3d in_target, qx;        // X_t and Q x
    double s = 0, nd = 0;                 // k / nd and w . x
  };

  PatchWarp(const ReferencePatch& patch, const Rigid3d& ref_from_world, const Rigid3d& target_from_world,
            const Camera& camera, int level);
  bool Warp(size_t i, Eigen::Vector2d* pixel, Eigen::Matrix<double, 2, 6>* d_ref = nullptr,
            Eigen::Matrix<double, 2, 6>* d_target = nullptr) const;
  // False when the ray misses the plane or the hit is behind the target camera.
  bool Project(const Eigen::Vector3d& ray, bool with_d_proj, Pixel* out) const;
  // d pixel / d (reference tangent, target tangent), 2 x 12; `p` projected with d_proj.
  Eigen::Matrix<double, 2, 12> Jacobian(const Eigen::Vector3d& ray, const Pixel& p) const;

 private:
  const ReferencePatch& patch_;
  const Camera& camera_;
  Eigen::Matrix3d q_;   // R_t R_r^T
  Eigen::Vector3d w_;   // R_r n: n . d = w . x for the world ray direction d = R_r^T x
  Eigen::Vector3d b_;   // R_t c_r + t_t: the reference centre in the target frame
  double k_;            // n . (p - c_r)
  double scale_;
  bool pinhole_;        // no distortion: project inline with the level's focal lengths
  double fx_, fy_, cx_, cy_;
};

// One pixel of PatchWarp (for tests and one-off use).
bool WarpToTarget(const ReferencePatch& patch, size_t i, const Rigid3d& ref_from_world, const Rigid3d& target_from_world,
                  const Camera& camera, int level, Eigen::Vector2d* pixel, Eigen::Matrix<double, 2, 6>* d_ref = nullptr,
                  Eigen::Matrix<double, 2, 6>* d_target = nullptr);

// The paper's plane-induced homography (pinhole K, level 0): target pixel ~ H * reference pixel.
Eigen::Matrix3d PlaneHomography(const Eigen::Matrix3d& k, const Rigid3d& ref_from_world, const Rigid3d& target_from_world,
                                const Eigen::Vector3d& point, const Eigen::Vector3d& normal);

// Parameter blocks: reference cam_from_world (7), target cam_from_world (7), eps_ref (1), eps_target (1).
// Residuals: 3 per patch pixel. A pixel that leaves the target image gives zero residuals.
class PhotometricCost : public ceres::CostFunction {
 public:
  // Evaluate() fails outside this exposure range, so that Ceres rejects a step that leaves it (an
  // exposure near 0 would make 1/eps explode).
  static constexpr double kMinExposure = 0.05, kMaxExposure = 20.0;
  // Residuals are divided by `sigma` (image noise, 8-bit levels); weighted=false drops the exposure
  // covariance weight w (for the test that shows why it is needed).
  PhotometricCost(const ReferencePatch* patch, const FloatImage* target, const Camera* camera, int level,
                  double sigma = 1.0, bool weighted = true);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  // Jacobians in the poses' tangent spaces (rows: residuals; 6 columns each) and for the exposures.
  bool EvaluateTangent(double const* const* parameters, double* residuals, Eigen::MatrixXd* d_ref_pose,
                       Eigen::MatrixXd* d_target_pose, Eigen::VectorXd* d_eps_ref, Eigen::VectorXd* d_eps_target) const;
  // The block's Gauss-Newton terms for a solver that keeps no Jacobian (visual/direct_solver.h):
  // with J the tangent Jacobian (columns: reference pose 6, target pose 6, eps_ref, eps_target),
  // sets jtj to J^T J, jtr to J^T r and |r|^2. False outside the exposure range, as Evaluate().
  using Matrix14 = Eigen::Matrix<double, 14, 14>;
  using Vector14 = Eigen::Matrix<double, 14, 1>;
  bool NormalEquations(double const* const* parameters, Matrix14* jtj, Vector14* jtr, double* squared_norm) const;

 private:
  template <typename PixelSink>
  void EvaluatePixels(double const* const* parameters, double* residuals, bool jacobians, PixelSink&& pixel_sink) const;
  template <typename RowSink>
  void EvaluateRows(double const* const* parameters, double* residuals, bool jacobians, RowSink&& row_sink) const;

  const ReferencePatch* patch_;
  const FloatImage* target_;
  const Camera* camera_;
  int level_;
  double inv_sigma_;
  bool weighted_;
};

// cam_from_world <-> the 7-number block (qx qy qz qw tx ty tz).
void PoseToBlock(const Rigid3d& cam_from_world, double* block);
Rigid3d BlockToPose(const double* block);

}  // namespace lvba
