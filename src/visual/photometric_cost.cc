#include "visual/photometric_cost.h"

#include <cmath>

#include "visual/pose_manifold.h"

#include "geometry/rigid3.h"

namespace lvba {
void PoseToBlock(const Rigid3d& p, double* b) {
  b[0] = p.rotation.x(), b[1] = p.rotation.y(), b[2] = p.rotation.z(), b[3] = p.rotation.w();
  b[4] = p.translation.x(), b[5] = p.translation.y(), b[6] = p.translation.z();
}

Rigid3d BlockToPose(const double* b) {
  return Rigid3d(Eigen::Quaterniond(b[3], b[0], b[1], b[2]), Eigen::Vector3d(b[4], b[5], b[6]));
}

bool WarpToTarget(const ReferencePatch& patch, size_t i, const Rigid3d& ref_from_world, const Rigid3d& target_from_world,
                  const Camera& camera, int level, Eigen::Vector2d* pixel, Eigen::Matrix<double, 2, 6>* d_ref,
                  Eigen::Matrix<double, 2, 6>* d_target) {
  const Eigen::Matrix3d r_ref = ref_from_world.rotation.toRotationMatrix();
  const Eigen::Vector3d& x = patch.rays[i];
  const Eigen::Vector3d centre = -(r_ref.transpose() * ref_from_world.translation);
  const Eigen::Vector3d d = r_ref.transpose() * x;
  const double nd = patch.normal.dot(d);
  if (std::abs(nd) < 1e-9) return false;
  const double s = patch.normal.dot(patch.point - centre) / nd;
  if (!(s > 0)) return false;
  const Eigen::Vector3d world = centre + s * d;
  const Eigen::Vector3d in_target = target_from_world * world;
  if (in_target.z() < 1e-3) return false;
  Eigen::Matrix<double, 2, 3> d_proj;
  const double scale = 1.0 / std::pow(2.0, level);
  *pixel = camera.ImgFromCam(in_target, &d_proj) * scale;
  d_proj *= scale;
  if (d_target != nullptr) {
    // Target: X_t <- Exp(phi) X_t + rho.
    d_target->leftCols<3>() = -d_proj * SkewSymmetric(in_target);
    d_target->rightCols<3>() = d_proj;
  }
  if (d_ref != nullptr) {
    // Reference: the ray (centre c, direction d) moves; the hit X = c + s d on the fixed plane has
    // dX/dc = M and dX/dd = s M with M = I - d n^T / (n^T d). Under the left perturbation of
    // ref_from_world, dc = -R^T rho and dd = R^T [x]x phi.
    const Eigen::Matrix3d m = Eigen::Matrix3d::Identity() - d * patch.normal.transpose() / nd;
    const Eigen::Matrix3d r_t = target_from_world.rotation.toRotationMatrix();
    const Eigen::Matrix<double, 2, 3> d_world = d_proj * r_t;
    d_ref->leftCols<3>() = d_world * (s * m * r_ref.transpose() * SkewSymmetric(x));
    d_ref->rightCols<3>() = d_world * (-m * r_ref.transpose());
  }
  return true;
}

Eigen::Matrix3d PlaneHomography(const Eigen::Matrix3d& k, const Rigid3d& ref_from_world, const Rigid3d& target_from_world,
                                const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  // The paper's symbols: R, t are world_from_cam (t = camera position).
  const Rigid3d world_from_ref = ref_from_world.Inverse(), world_from_target = target_from_world.Inverse();
  const Eigen::Matrix3d r_r = world_from_ref.rotation.toRotationMatrix(), r_t = world_from_target.rotation.toRotationMatrix();
  const Eigen::Vector3d& t_r = world_from_ref.translation;
  const Eigen::Vector3d& t_t = world_from_target.translation;
  return k * r_t.transpose() * (n.dot(p - t_r) * Eigen::Matrix3d::Identity() + (t_r - t_t) * n.transpose()) * r_r * k.inverse();
}

PhotometricCost::PhotometricCost(const ReferencePatch* patch, const FloatImage* target, const Camera* camera, int level,
                                 double sigma, bool weighted)
    : patch_(patch), target_(target), camera_(camera), level_(level), inv_sigma_(1.0 / sigma), weighted_(weighted) {
  set_num_residuals(static_cast<int>(3 * patch->rays.size()));
  *mutable_parameter_block_sizes() = {7, 7, 1, 1};
}

bool PhotometricCost::EvaluateTangent(double const* const* parameters, double* residuals, Eigen::MatrixXd* d_ref_pose,
                                      Eigen::MatrixXd* d_target_pose, Eigen::VectorXd* d_eps_ref,
                                      Eigen::VectorXd* d_eps_target) const {
  const Rigid3d ref = BlockToPose(parameters[0]), target = BlockToPose(parameters[1]);
  const double eps_r = parameters[2][0], eps_t = parameters[3][0];
  const double a = 1.0 / (eps_r * eps_r) + 1.0 / (eps_t * eps_t);
  const double w = (weighted_ ? 1.0 / std::sqrt(a) : 1.0) * inv_sigma_;
  // dw/d eps = a^(-3/2) eps^-3 (zero when unweighted).
  const double dw_r = weighted_ ? inv_sigma_ * std::pow(a, -1.5) / (eps_r * eps_r * eps_r) : 0.0;
  const double dw_t = weighted_ ? inv_sigma_ * std::pow(a, -1.5) / (eps_t * eps_t * eps_t) : 0.0;
  const bool jac = d_ref_pose != nullptr;
  const int n = num_residuals();
  if (jac) {
    d_ref_pose->setZero(n, 6);
    d_target_pose->setZero(n, 6);
    d_eps_ref->setZero(n);
    d_eps_target->setZero(n);
  }
  for (size_t i = 0; i < patch_->rays.size(); ++i) {
    Eigen::Vector2d u;
    Eigen::Matrix<double, 2, 6> j_ref, j_target;
    Eigen::Vector3d value, gx, gy;
    const bool ok = WarpToTarget(*patch_, i, ref, target, *camera_, level_, &u, jac ? &j_ref : nullptr,
                                 jac ? &j_target : nullptr) &&
                    target_->Sample(u.x(), u.y(), &value, &gx, &gy);
    for (int c = 0; c < 3; ++c) {
      const int row = static_cast<int>(3 * i + c);
      if (!ok) {
        residuals[row] = 0;
        continue;
      }
      const double e = value[c] / eps_t - patch_->colors[i][c] / eps_r;
      residuals[row] = w * e;
      if (!jac) continue;
      const Eigen::RowVector2d grad(gx[c], gy[c]);
      d_ref_pose->row(row) = (w / eps_t) * grad * j_ref;
      d_target_pose->row(row) = (w / eps_t) * grad * j_target;
      (*d_eps_ref)[row] = dw_r * e + w * patch_->colors[i][c] / (eps_r * eps_r);
      (*d_eps_target)[row] = dw_t * e - w * value[c] / (eps_t * eps_t);
    }
  }
  return true;
}

bool PhotometricCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  if (jacobians == nullptr) return EvaluateTangent(parameters, residuals, nullptr, nullptr, nullptr, nullptr);
  Eigen::MatrixXd d_ref, d_target;
  Eigen::VectorXd d_er, d_et;
  EvaluateTangent(parameters, residuals, &d_ref, &d_target, &d_er, &d_et);
  const int n = num_residuals();
  using RowMajor7 = Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>;
  if (jacobians[0] != nullptr) Eigen::Map<RowMajor7>(jacobians[0], n, 7) = d_ref * TangentToAmbient(parameters[0]);
  if (jacobians[1] != nullptr) Eigen::Map<RowMajor7>(jacobians[1], n, 7) = d_target * TangentToAmbient(parameters[1]);
  if (jacobians[2] != nullptr) Eigen::Map<Eigen::VectorXd>(jacobians[2], n) = d_er;
  if (jacobians[3] != nullptr) Eigen::Map<Eigen::VectorXd>(jacobians[3], n) = d_et;
  return true;
}

}  // namespace lvba
