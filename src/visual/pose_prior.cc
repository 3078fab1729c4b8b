#include "visual/pose_prior.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/dynamic_autodiff_cost_function.h>

#include <Eigen/Geometry>

namespace lvba {

namespace {

// Blocks are (qx qy qz qw tx ty tz) = cam_from_world, as in pose_manifold.h.
template <typename T>
Eigen::Quaternion<T> Rotation(const T* b) {
  return Eigen::Quaternion<T>(b[3], b[0], b[1], b[2]);
}
template <typename T>
Eigen::Matrix<T, 3, 1> Translation(const T* b) {
  return Eigen::Matrix<T, 3, 1>(b[4], b[5], b[6]);
}

// 2 * vec(q), sign-fixed: the small-angle rotation vector of q.
template <typename T>
Eigen::Matrix<T, 3, 1> SmallRotationVector(const Eigen::Quaternion<T>& q) {
  const T sign = q.w() < T(0) ? T(-1) : T(1);
  return T(2) * sign * q.vec();
}

// Autodiff: a few hundred residuals per problem, not the hot path.
struct CorrectedPosePrior {
  CorrectedPosePrior(const Rigid3d& prior, double sr, double st) : prior_(prior), sr_(sr), st_(st) {}
  template <typename T>
  bool operator()(const T* x, const T* d, T* r) const {
    const Eigen::Quaternion<T> q_x = Rotation(x), q_d = Rotation(d);
    const Eigen::Quaternion<T> q_p = prior_.rotation.cast<T>();
    const Eigen::Quaternion<T> q_prior = q_d * q_p;
    const Eigen::Matrix<T, 3, 1> t_prior = q_d * prior_.translation.cast<T>() + Translation(d);
    const Eigen::Matrix<T, 3, 1> rot = SmallRotationVector(q_x * q_prior.conjugate());
    // Camera centres (-R^T t), so the translation residual does not mix in the rotation error.
    const Eigen::Matrix<T, 3, 1> c_x = -(q_x.conjugate() * Translation(x));
    const Eigen::Matrix<T, 3, 1> c_prior = -(q_prior.conjugate() * t_prior);
    for (int k = 0; k < 3; ++k) {
      r[k] = rot[k] / T(sr_);
      r[3 + k] = (c_x[k] - c_prior[k]) / T(st_);
    }
    return true;
  }
  Rigid3d prior_;
  double sr_, st_;
};

struct CorrectionPrior {
  CorrectionPrior(double sr, double st) : sr_(sr), st_(st) {}
  template <typename T>
  bool operator()(const T* d, T* r) const {
    const Eigen::Matrix<T, 3, 1> rot = SmallRotationVector(Rotation(d));
    for (int k = 0; k < 3; ++k) {
      r[k] = rot[k] / T(sr_);
      r[3 + k] = d[4 + k] / T(st_);
    }
    return true;
  }
  double sr_, st_;
};

// The saturated mean over frames of CorrectedPosePrior's centre difference. Parameter blocks
// x_0..x_{n-1}, D.
struct CommonOffsetPrior {
  CommonOffsetPrior(std::vector<Rigid3d> priors, double st, double saturation)
      : priors_(std::move(priors)), st_(st), saturation_(saturation) {}
  template <typename T>
  bool operator()(T const* const* blocks, T* r) const {
    const size_t n = priors_.size();
    const T* d = blocks[n];
    const Eigen::Quaternion<T> q_d = Rotation(d);
    Eigen::Matrix<T, 3, 1> sum = Eigen::Matrix<T, 3, 1>::Zero();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Quaternion<T> q_prior = q_d * priors_[i].rotation.cast<T>();
      const Eigen::Matrix<T, 3, 1> t_prior = q_d * priors_[i].translation.cast<T>() + Translation(d);
      const Eigen::Matrix<T, 3, 1> c_x = -(Rotation(blocks[i]).conjugate() * Translation(blocks[i]));
      const Eigen::Matrix<T, 3, 1> deviation = c_x + q_prior.conjugate() * t_prior;  // centre(x_i) - centre(D * P_i)
      for (int k = 0; k < 3; ++k) sum[k] += T(saturation_) * tanh(deviation[k] / T(saturation_));
    }
    for (int k = 0; k < 3; ++k) r[k] = sum[k] / (T(double(n)) * T(st_));
    return true;
  }
  std::vector<Rigid3d> priors_;
  double st_, saturation_;
};

}  // namespace

ceres::CostFunction* MakeCommonOffsetPriorCost(const std::vector<Rigid3d>& prior_cam_from_world, double sigma_m,
                                               double saturation_m) {
  // Stride 8: derivatives are propagated a pose and a bit of parameters at a time.
  auto* cost = new ceres::DynamicAutoDiffCostFunction<CommonOffsetPrior, 8>(
      new CommonOffsetPrior(prior_cam_from_world, sigma_m, saturation_m));
  for (size_t i = 0; i <= prior_cam_from_world.size(); ++i) cost->AddParameterBlock(7);
  cost->SetNumResiduals(3);
  return cost;
}

ceres::CostFunction* MakeCorrectedPosePriorCost(const Rigid3d& prior_cam_from_world, double sigma_rad, double sigma_m) {
  return new ceres::AutoDiffCostFunction<CorrectedPosePrior, 6, 7, 7>(
      new CorrectedPosePrior(prior_cam_from_world, sigma_rad, sigma_m));
}

ceres::CostFunction* MakeCorrectionPriorCost(double sigma_rad, double sigma_m) {
  return new ceres::AutoDiffCostFunction<CorrectionPrior, 6, 7>(new CorrectionPrior(sigma_rad, sigma_m));
}

}  // namespace lvba
