#include "geometry/twist.h"

#include <cmath>

namespace lvba {
namespace {

// Below this angle the closed forms lose precision to cancellation; their series take over.
constexpr double kSmallAngle = 1e-5;

// V(phi) = I + (1 - cos t) / t^2 K + (t - sin t) / t^3 K^2, K = [phi]x, t = |phi|.
Eigen::Matrix3d LeftJacobian(const Eigen::Vector3d& phi) {
  const double t = phi.norm();
  const Eigen::Matrix3d k = SkewSymmetric(phi);
  if (t < kSmallAngle) return Eigen::Matrix3d::Identity() + 0.5 * k + k * k / 6.0;
  return Eigen::Matrix3d::Identity() + (1 - std::cos(t)) / (t * t) * k + (t - std::sin(t)) / (t * t * t) * k * k;
}

Eigen::Matrix3d InverseLeftJacobian(const Eigen::Vector3d& phi) {
  const double t = phi.norm();
  const Eigen::Matrix3d k = SkewSymmetric(phi);
  if (t < kSmallAngle) return Eigen::Matrix3d::Identity() - 0.5 * k + k * k / 12.0;
  const double c = (1 - t * std::sin(t) / (2 * (1 - std::cos(t)))) / (t * t);
  return Eigen::Matrix3d::Identity() - 0.5 * k + c * k * k;
}

Eigen::Vector3d LogSO3(const Eigen::Quaterniond& q_in) {
  // The hemisphere with w >= 0 gives the angle in [0, pi].
  const Eigen::Quaterniond q = q_in.w() < 0 ? Eigen::Quaterniond(-q_in.coeffs()) : q_in;
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 0.5 * kSmallAngle) return 2.0 * v / q.w();  // sin(t/2) ~ t/2
  return 2.0 * std::atan2(s, q.w()) * v / s;
}

}  // namespace

Vector6d LogRigid3d(const Rigid3d& b_from_a) {
  const Eigen::Vector3d phi = LogSO3(b_from_a.rotation);
  Vector6d twist;
  twist << InverseLeftJacobian(phi) * b_from_a.translation, phi;
  return twist;
}

Rigid3d ExpRigid3d(const Vector6d& twist) {
  const Eigen::Vector3d rho = twist.head<3>(), phi = twist.tail<3>();
  return Rigid3d(ExpSO3(phi), LeftJacobian(phi) * rho);
}

Rigid3d InterpolateConstantTwist(const Rigid3d& a, const Rigid3d& b, double s) {
  return a * ExpRigid3d(s * LogRigid3d(a.Inverse() * b));
}

}  // namespace lvba
