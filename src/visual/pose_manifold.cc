#include "visual/pose_manifold.h"

#include <cmath>

#include <Eigen/Geometry>

#include "geometry/rigid3.h"

namespace lvba {
namespace {

// d(ambient)/d(tangent) at delta = 0: rows qx qy qz qw tx ty tz, columns phi, rho.
Eigen::Matrix<double, 7, 6> PlusJacobianAt(const double* x) {
  const Eigen::Vector3d qv(x[0], x[1], x[2]);
  const double qw = x[3];
  const Eigen::Vector3d t(x[4], x[5], x[6]);
  Eigen::Matrix<double, 7, 6> p = Eigen::Matrix<double, 7, 6>::Zero();
  p.block<3, 3>(0, 0) = 0.5 * (qw * Eigen::Matrix3d::Identity() - SkewSymmetric(qv));
  p.block<1, 3>(3, 0) = -0.5 * qv.transpose();
  p.block<3, 3>(4, 0) = -SkewSymmetric(t);
  p.block<3, 3>(4, 3) = Eigen::Matrix3d::Identity();
  return p;
}

}  // namespace

Eigen::Matrix<double, 6, 6> LeftPerturbationAdjoint(const Rigid3d& f) {
  const Eigen::Matrix3d r = f.rotation.toRotationMatrix();
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero();
  a.block<3, 3>(0, 0) = r;
  a.block<3, 3>(3, 0) = SkewSymmetric(f.translation) * r;
  a.block<3, 3>(3, 3) = r;
  return a;
}

Rigid3d PerturbCamFromWorld(const Rigid3d& cam_from_world, const Eigen::Matrix<double, 6, 1>& delta) {
  const Eigen::Quaterniond dq = ExpSO3(delta.head<3>());
  return Rigid3d((dq * cam_from_world.rotation).normalized(), dq * cam_from_world.translation + delta.tail<3>());
}

bool CamFromWorldManifold::Plus(const double* x, const double* delta, double* out) const {
  const Rigid3d moved = PerturbCamFromWorld(Rigid3d(Eigen::Quaterniond(x[3], x[0], x[1], x[2]), Eigen::Vector3d(x[4], x[5], x[6])),
                                            Eigen::Map<const Eigen::Matrix<double, 6, 1>>(delta));
  const Eigen::Quaterniond& q2 = moved.rotation;
  const Eigen::Vector3d& t2 = moved.translation;
  out[0] = q2.x(), out[1] = q2.y(), out[2] = q2.z(), out[3] = q2.w();
  out[4] = t2.x(), out[5] = t2.y(), out[6] = t2.z();
  return true;
}

bool CamFromWorldManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> out(jacobian);
  out = PlusJacobianAt(x);
  return true;
}

// The rotation part is the logarithm of the quaternion qy qx^-1 itself, not of the rotation it
// stands for: with the half angle atan2(|v|, w) in [0, pi] (w may be negative) the tangent's angle
// runs over [0, 2 pi), and Plus(x, Minus(y, x)) returns y with its sign. Taking |w| (the shortest
// rotation) returned -y for about one pair in five, which Ceres' manifold invariants reject.
bool CamFromWorldManifold::Minus(const double* y, const double* x, double* out) const {
  const Eigen::Quaterniond qy(y[3], y[0], y[1], y[2]), qx(x[3], x[0], x[1], x[2]);
  const Eigen::Quaterniond dq = qy * qx.conjugate();
  const double v = dq.vec().norm();
  const Eigen::Vector3d phi = v > 1e-15 ? Eigen::Vector3d(2 * std::atan2(v, dq.w()) / v * dq.vec())
                                        : Eigen::Vector3d(2 * dq.vec() / dq.w());
  const Eigen::Vector3d rho = Eigen::Vector3d(y[4], y[5], y[6]) - ExpSO3(phi) * Eigen::Vector3d(x[4], x[5], x[6]);
  for (int k = 0; k < 3; ++k) out[k] = phi[k], out[3 + k] = rho[k];
  return true;
}

bool CamFromWorldManifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> out(jacobian);
  out = TangentToAmbient(x);
  return true;
}

Eigen::Matrix<double, 6, 7> TangentToAmbient(const double* x) {
  // P = [[A, 0], [B, I]] with A^T A = I / 4 for a unit quaternion: L = [[4 A^T, 0], [-4 B A^T, I]].
  const Eigen::Matrix<double, 7, 6> p = PlusJacobianAt(x);
  const Eigen::Matrix<double, 4, 3> a = p.block<4, 3>(0, 0);
  const Eigen::Matrix3d b = p.block<3, 3>(4, 0);
  Eigen::Matrix<double, 6, 7> l = Eigen::Matrix<double, 6, 7>::Zero();
  l.block<3, 4>(0, 0) = 4 * a.transpose();
  l.block<3, 4>(3, 0) = -4 * b * a.transpose();
  l.block<3, 3>(3, 4) = Eigen::Matrix3d::Identity();
  return l;
}

}  // namespace lvba
