#pragma once
// The pose parameter block of the photometric BA: cam_from_world as 7 numbers (qx qy qz qw tx ty tz,
// Eigen's quaternion order), COLMAP's convention, with a left perturbation on SE(3) as its manifold:
//   Plus((q, t), (phi, rho)) = (Exp(phi) q, Exp(phi) t + rho),
// i.e. a small motion expressed in the camera frame. Cost functions compute Jacobians in this
// tangent space and map them to the ambient block with TangentToAmbient().

#include <ceres/manifold.h>

#include <Eigen/Core>

#include "geometry/rigid3.h"

namespace lvba {

// Plus on a Rigid3d: (Exp(phi) q, Exp(phi) t + rho) for delta = (phi, rho).
Rigid3d PerturbCamFromWorld(const Rigid3d& cam_from_world, const Eigen::Matrix<double, 6, 1>& delta);

// For poses tied as follower = F * leader (cam_from_world), a left perturbation of the leader is
// F's adjoint times it for the follower: phi' = R phi, rho' = R rho + t x (R phi), F = (R, t).
Eigen::Matrix<double, 6, 6> LeftPerturbationAdjoint(const Rigid3d& follower_from_leader);

class CamFromWorldManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// A left inverse L (6 x 7) of PlusJacobian at x: an ambient Jacobian J_tangent * L satisfies
// (J_tangent * L) * PlusJacobian = J_tangent, which is all Ceres uses.
Eigen::Matrix<double, 6, 7> TangentToAmbient(const double* x);

}  // namespace lvba
