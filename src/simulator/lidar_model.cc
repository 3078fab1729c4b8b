#include "simulator/lidar_model.h"

#include <cmath>

namespace lvba {

bool IsKnownLidarModel(const std::string& model) {
  return model == "spinning32" || model == "spinning64" || model == "livox";
}

std::vector<Eigen::Vector3d> LidarBeamDirections(const std::string& model, int frame_index) {
  std::vector<Eigen::Vector3d> directions;
  const double deg = M_PI / 180.0;
  if (model == "livox") {
    const int n = 24000;
    directions.reserve(n);
    const double half_fov = 35.0 * deg;
    for (int i = 0; i < n; ++i) {
      // Rose curve r = cos(k * theta) swept with an irrational rotation: a non-repetitive pattern.
      const double s = (i + frame_index * n) * 0.001;
      const double r = half_fov * std::abs(std::cos(5.0 * s));
      const double phi = s + 0.618034 * s * 0.01;
      const double az = r * std::cos(phi), el = r * std::sin(phi);
      directions.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
    return directions;
  }
  const int beams = model == "spinning32" ? 32 : 64;
  const double el_min = (model == "spinning32" ? -30.67 : -24.9) * deg;
  const double el_max = (model == "spinning32" ? 10.67 : 2.0) * deg;
  const int columns = 1800;
  directions.reserve(size_t(beams) * columns);
  for (int c = 0; c < columns; ++c) {
    const double az = 2 * M_PI * c / columns;
    for (int b = 0; b < beams; ++b) {
      const double el = el_min + (el_max - el_min) * b / (beams - 1);
      directions.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
  }
  return directions;
}

double LidarRangeNoise(const std::string& model) { return model == "livox" ? 0.02 : 0.015; }
double LidarMaxRange(const std::string& model) { return model == "livox" ? 200.0 : 100.0; }

}  // namespace lvba
