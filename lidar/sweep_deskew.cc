#include "lidar/sweep_deskew.h"

#include <cmath>

#include <Eigen/Geometry>

#include "geometry/twist.h"

namespace lvba {

double SweepFraction(const Eigen::Vector3d& p, bool clockwise) {
  const double azimuth = std::atan2(p.y(), p.x());  // (-pi, pi]
  const double f = clockwise ? (M_PI - azimuth) / (2 * M_PI) : (azimuth + M_PI) / (2 * M_PI);
  return std::clamp(f, 0.0, 1.0);
}

namespace {

// The pose at fraction f: piecewise between start, the reference (identity) and end, on the
// constant-velocity screw from the reference to either end (on a turn a straight segment would
// cut the arc's chord).
Rigid3d PoseAt(const SweepMotion& m, double f) {
  const Rigid3d& far = f < m.reference_fraction ? m.ref_from_start : m.ref_from_end;
  const double span = f < m.reference_fraction ? m.reference_fraction : 1.0 - m.reference_fraction;
  const double w = span > 0 ? std::abs(f - m.reference_fraction) / span : 0.0;
  return InterpolateConstantTwist(Rigid3d(), far, w);
}

}  // namespace

Scan DeskewSweep(const Scan& scan, const SweepMotion& m) {
  // Poses per azimuth bin: 0.1 deg of head rotation is ~0.3 mm of travel at 10 m/s.
  constexpr int kBins = 3600;
  static_assert(kBins > 1);
  std::vector<Rigid3d> poses(kBins + 1);
  for (int b = 0; b <= kBins; ++b) poses[b] = PoseAt(m, double(b) / kBins);
  Scan out;
  out.reserve(scan.size());
  for (const LidarPoint& p : scan) {
    const Eigen::Vector3d x = p.Position();
    const int bin = static_cast<int>(std::lround(SweepFraction(x, m.clockwise) * kBins));
    const Eigen::Vector3d y = poses[bin] * x;
    out.push_back({float(y.x()), float(y.y()), float(y.z()), p.intensity});
  }
  return out;
}

}  // namespace lvba
