#pragma once
// Motion at constant velocity on SE(3). A sensor whose linear and angular velocity are constant in
// its own frame (a car or a walker turning steadily) moves along a screw, turning while it
// travels, so its path between two poses is an arc. Interpolating its pose by slerp of the
// rotation and lerp of the position cuts the arc's chord instead: at 10 m/s and 60 deg/s, LiDAR frames 0.1 s apart, the
// chord passes 1.3 cm inside the arc at mid-frame, and a camera prior taken there carries that
// error sideways.

#include <Eigen/Core>

#include "geometry/rigid3.h"

namespace lvba {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// The SE(3) logarithm of b_from_a as (rho, phi): phi the rotation vector, rho the translation
// part of the twist (translation = V(phi) rho). Rotation angles in [0, pi].
Vector6d LogRigid3d(const Rigid3d& b_from_a);
// The SE(3) exponential of (rho, phi); ExpRigid3d(LogRigid3d(t)) = t.
Rigid3d ExpRigid3d(const Vector6d& twist);

// a * Exp(s * Log(a^-1 * b)) for world_from_sensor transforms a (s = 0) and b (s = 1): the pose
// of a sensor moving from a to b at constant velocity in its own frame. s outside [0, 1]
// extrapolates that motion.
Rigid3d InterpolateConstantTwist(const Rigid3d& a, const Rigid3d& b, double s);

}  // namespace lvba
