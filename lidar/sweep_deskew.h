#pragma once
// Motion compensation of a spinning LiDAR's sweep. A sweep of ~0.1 s is not one instant: at 10 m/s
// the car moves a metre while the head turns once, and a scan read as if instantaneous is smeared
// along the road by up to that much (KITTI raw's scans are not compensated). Each point's time
// follows from its azimuth; the point is moved into the sensor frame at the scan's reference time.

#include "geometry/rigid3.h"
#include "lidar/scan.h"

namespace lvba {

struct SweepMotion {
  // Sensor poses at the sweep's start and end, in the frame of the sensor at the reference time.
  Rigid3d ref_from_start, ref_from_end;
  // Where the reference time falls in the sweep, 0 (start) .. 1 (end).
  double reference_fraction = 0.5;
  // The head turns clockwise seen from above (azimuth atan2(y, x) decreasing, as Velodynes do),
  // starting and ending facing backwards (azimuth +-pi).
  bool clockwise = true;
};

// Fraction of the sweep, 0..1, at which a point of this azimuth was measured.
double SweepFraction(const Eigen::Vector3d& point, bool clockwise);

// Points moved into the reference frame. Deterministic; no allocation besides the result.
Scan DeskewSweep(const Scan& scan, const SweepMotion& motion);

}  // namespace lvba
