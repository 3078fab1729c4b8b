#include "visual/plane_support.h"

#include <cmath>

namespace lvba {

PlaneSupport::PlaneSupport(const std::vector<PlanePoint>& points, double radius, double tolerance)
    : points_(&points), radius_(radius), tolerance_(tolerance) {
  for (size_t k = 0; k < points.size(); ++k) cells_[VoxelKeyOf(points[k].xyz, radius)].push_back(static_cast<uint32_t>(k));
}

bool PlaneSupport::Supports(const Eigen::Vector3d& spot, const Eigen::Vector3d& plane_point,
                            const Eigen::Vector3d& normal) const {
  const VoxelKey c = VoxelKeyOf(spot, radius_);
  const double r2 = radius_ * radius_;
  for (int64_t dz = -1; dz <= 1; ++dz) {
    for (int64_t dy = -1; dy <= 1; ++dy) {
      for (int64_t dx = -1; dx <= 1; ++dx) {
        auto it = cells_.find({c.x + dx, c.y + dy, c.z + dz});
        if (it == cells_.end()) continue;
        for (uint32_t k : it->second) {
          const PlanePoint& p = (*points_)[k];
          if ((p.xyz - spot).squaredNorm() > r2) continue;
          if (std::abs(p.normal.dot(normal)) < 0.9) continue;
          if (std::abs(normal.dot(p.xyz - plane_point)) > tolerance_) continue;
          return true;
        }
      }
    }
  }
  return false;
}

}  // namespace lvba
