#include "geometry/rigid3.h"

#include <algorithm>
#include <cmath>

namespace lvba {

Rigid3d Rigid3d::Inverse() const {
  const Eigen::Quaterniond inv = rotation.conjugate();
  return Rigid3d(inv, -(inv * translation));
}

Eigen::Matrix4d Rigid3d::ToMatrix4d() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation.toRotationMatrix();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Matrix<double, 3, 4> Rigid3d::ToMatrix3x4d() const { return ToMatrix4d().topRows<3>(); }

Rigid3d Rigid3d::FromMatrix4d(const Eigen::Matrix4d& matrix) {
  const Eigen::Matrix3d r = matrix.topLeftCorner<3, 3>();
  // Project onto SO(3) with an SVD first: Eigen's quaternion-from-matrix assumes orthonormality.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d rot = svd.matrixU() * svd.matrixV().transpose();
  if (rot.determinant() < 0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) *= -1.0;
    rot = u * svd.matrixV().transpose();
  }
  return Rigid3d(Eigen::Quaterniond(rot), matrix.topRightCorner<3, 1>());
}

Eigen::Vector3d Rigid3d::OriginInSource() const { return -(rotation.conjugate() * translation); }

Rigid3d operator*(const Rigid3d& c_from_b, const Rigid3d& b_from_a) {
  return Rigid3d(c_from_b.rotation * b_from_a.rotation,
                 c_from_b.rotation * b_from_a.translation + c_from_b.translation);
}

Rigid3d InterpolateRigid3d(const Rigid3d& a, const Rigid3d& b, double s) {
  return Rigid3d(a.rotation.slerp(s, b.rotation), (1.0 - s) * a.translation + s * b.translation);
}

double RotationDifferenceDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const double w = std::min(1.0, std::abs((a.conjugate() * b).normalized().w()));
  return 2.0 * std::acos(w) * 180.0 / M_PI;
}

double TranslationDifference(const Rigid3d& a, const Rigid3d& b) {
  return (a.translation - b.translation).norm();
}

}  // namespace lvba
