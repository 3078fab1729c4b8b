#pragma once
// Integer voxel coordinates of a point for a cubic grid of a given size, hashable and ordered
// (ordered so that maps built from them can be iterated deterministically).

#include <cmath>
#include <cstdint>
#include <tuple>

#include <Eigen/Core>

namespace lvba {

struct VoxelKey {
  int64_t x = 0, y = 0, z = 0;
  bool operator==(const VoxelKey& o) const { return x == o.x && y == o.y && z == o.z; }
  bool operator<(const VoxelKey& o) const { return std::tie(x, y, z) < std::tie(o.x, o.y, o.z); }
};

struct VoxelKeyHash {
  size_t operator()(const VoxelKey& k) const {
    return static_cast<size_t>(k.x * 73856093LL ^ k.y * 19349663LL ^ k.z * 83492791LL);
  }
};

inline VoxelKey VoxelKeyOf(const Eigen::Vector3d& p, double size) {
  return {static_cast<int64_t>(std::floor(p.x() / size)), static_cast<int64_t>(std::floor(p.y() / size)),
          static_cast<int64_t>(std::floor(p.z() / size))};
}

}  // namespace lvba
