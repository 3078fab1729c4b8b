#pragma once
// Beam directions (LiDAR frame: x forward, y left, z up) of the simulated sensors:
//   spinning32  32 beams over -30.67..+10.67 deg elevation, 0.2 deg azimuth steps (HDL-32E-like)
//   spinning64  64 beams over -24.9..+2.0 deg, 0.2 deg steps (HDL-64E-like, as on KITTI)
//   livox       non-repetitive rosette over a 70 deg forward cone, 24k points per 0.1 s frame
//               (Avia-like); the pattern advances from frame to frame, as the real one does.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace lvba {

bool IsKnownLidarModel(const std::string& model);
std::vector<Eigen::Vector3d> LidarBeamDirections(const std::string& model, int frame_index);
// 1-sigma range noise (m) and maximum range (m) of the model.
double LidarRangeNoise(const std::string& model);
double LidarMaxRange(const std::string& model);

}  // namespace lvba
