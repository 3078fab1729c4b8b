#pragma once
// A rigid transform b_from_a: x_b = rotation * x_a + translation. Names of variables of this type
// always say the direction (cam_from_world, world_from_lidar): never a bare "pose".

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace lvba {

struct Rigid3d {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3d() = default;
  // Normalises the rotation only when it is measurably off unit length: renormalising a unit
  // quaternion changes its last bits, and file round trips must be exact.
  Rigid3d(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation)
      : rotation(std::abs(rotation.squaredNorm() - 1.0) > 1e-14 ? rotation.normalized() : rotation),
        translation(translation) {}

  Rigid3d Inverse() const;
  Eigen::Matrix4d ToMatrix4d() const;
  Eigen::Matrix<double, 3, 4> ToMatrix3x4d() const;
  // The rotation block is re-orthonormalised (through the quaternion), so a 4x4 read from a text
  // file with 6-digit precision still gives a proper rotation.
  static Rigid3d FromMatrix4d(const Eigen::Matrix4d& matrix);

  // Position of the source frame's origin in the target frame (the translation), and the
  // position of the target frame's origin in the source frame (e.g. a camera centre from
  // cam_from_world).
  Eigen::Vector3d OriginInSource() const;
};

inline Eigen::Vector3d operator*(const Rigid3d& b_from_a, const Eigen::Vector3d& x_a) {
  return b_from_a.rotation * x_a + b_from_a.translation;
}

// c_from_a = c_from_b * b_from_a.
Rigid3d operator*(const Rigid3d& c_from_b, const Rigid3d& b_from_a);

// Interpolates two transforms of the same direction: slerp of rotation, lerp of translation,
// s = 0 gives a, s = 1 gives b. Use it on world_from_sensor transforms, whose translation is the
// sensor position, so the path between two poses is a straight segment.
Rigid3d InterpolateRigid3d(const Rigid3d& a, const Rigid3d& b, double s);

// [v]x, the cross-product matrix: [v]x w = v x w.
inline Eigen::Matrix3d SkewSymmetric(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// The SO(3) exponential of a rotation vector (angle times axis) as a unit quaternion; below
// 1e-12 rad its first-order form, where phi / |phi| loses precision.
inline Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, phi / angle));
}

// Rotation angle of a.rotation^-1 * b.rotation in degrees, and distance of the translations.
double RotationDifferenceDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);
double TranslationDifference(const Rigid3d& a, const Rigid3d& b);

}  // namespace lvba
