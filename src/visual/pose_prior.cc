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

// centre(x) - centre(D * P) (centres -R^T t), from the pose blocks x and D and the prior P.
template <typename T>
Eigen::Matrix<T, 3, 1> CentreDeviation(const T* x, const T* d, const Rigid3d& prior) {
  const Eigen::Quaternion<T> q_d = Rotation(d);
  const Eigen::Quaternion<T> q_prior = q_d * prior.rotation.cast<T>();
  const Eigen::Matrix<T, 3, 1> t_prior = q_d * prior.translation.cast<T>() + Translation(d);
  return -(Rotation(x).conjugate() * Translation(x)) + q_prior.conjugate() * t_prior;
}

// Whitened difference of pose block x from the pose (q, t): the small rotation vector of x * q^-1
// over sr and the camera centres' difference over st (centres, so that the translation residual
// does not mix in the rotation error).
template <typename T>
void WhitenedPoseDifference(const T* x, const Eigen::Quaternion<T>& q, const Eigen::Matrix<T, 3, 1>& t, double sr,
                            double st, T* r) {
  const Eigen::Matrix<T, 3, 1> rot = SmallRotationVector(Rotation(x) * q.conjugate());
  const Eigen::Matrix<T, 3, 1> deviation = -(Rotation(x).conjugate() * Translation(x)) + q.conjugate() * t;
  for (int k = 0; k < 3; ++k) {
    r[k] = rot[k] / T(sr);
    r[3 + k] = deviation[k] / T(st);
  }
}

// Autodiff: a few hundred residuals per problem, not the hot path.
struct CorrectedPosePrior {
  CorrectedPosePrior(const Rigid3d& prior, double sr, double st) : prior_(prior), sr_(sr), st_(st) {}
  template <typename T>
  bool operator()(const T* x, const T* d, T* r) const {
    // D * P.
    const Eigen::Quaternion<T> q_prior = Rotation(d) * prior_.rotation.cast<T>();
    const Eigen::Matrix<T, 3, 1> t_prior = Rotation(d) * prior_.translation.cast<T>() + Translation(d);
    WhitenedPoseDifference(x, q_prior, t_prior, sr_, st_, r);
    return true;
  }
  Rigid3d prior_;
  double sr_, st_;
};

struct RigTie {
  RigTie(const Rigid3d& relative, double sr, double st) : relative_(relative), sr_(sr), st_(st) {}
  template <typename T>
  bool operator()(const T* follower, const T* leader, const T* e, T* r) const {
    // predicted = E * R * leader.
    const Eigen::Quaternion<T> q_er = Rotation(e) * relative_.rotation.cast<T>();
    const Eigen::Matrix<T, 3, 1> t_er = Rotation(e) * relative_.translation.cast<T>() + Translation(e);
    const Eigen::Quaternion<T> q_pred = q_er * Rotation(leader);
    const Eigen::Matrix<T, 3, 1> t_pred = q_er * Translation(leader) + t_er;
    WhitenedPoseDifference(follower, q_pred, t_pred, sr_, st_, r);
    return true;
  }
  Rigid3d relative_;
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
    Eigen::Matrix<T, 3, 1> sum = Eigen::Matrix<T, 3, 1>::Zero();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Matrix<T, 3, 1> deviation = CentreDeviation(blocks[i], blocks[n], priors_[i]);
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

ceres::CostFunction* MakeRigTieCost(const Rigid3d& follower_from_leader, double sigma_rad, double sigma_m) {
  return new ceres::AutoDiffCostFunction<RigTie, 6, 7, 7, 7>(new RigTie(follower_from_leader, sigma_rad, sigma_m));
}

ceres::CostFunction* MakeCorrectionPriorCost(double sigma_rad, double sigma_m) {
  return new ceres::AutoDiffCostFunction<CorrectionPrior, 6, 7>(new CorrectionPrior(sigma_rad, sigma_m));
}

}  // namespace lvba
