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

// In unsigned arithmetic: the same values as the signed products wherever those did not overflow,
// and defined where they would (a scan of random bytes holds coordinates near 1e38).
struct VoxelKeyHash {
  size_t operator()(const VoxelKey& k) const {
    return static_cast<size_t>(static_cast<uint64_t>(k.x) * 73856093ull ^ static_cast<uint64_t>(k.y) * 19349663ull ^
                               static_cast<uint64_t>(k.z) * 83492791ull);
  }
};

// Coordinates beyond +-2^62 voxels (and NaN, at the low end) are clamped: casting them to int64
// is undefined. No real map comes near (2^62 voxels of 1 mm are 4.6e12 km).
inline int64_t VoxelIndexOf(double coordinate, double size) {
  constexpr double kLimit = 4611686018427387904.0;  // 2^62
  const double v = std::floor(coordinate / size);
  if (!(v > -kLimit)) return static_cast<int64_t>(-kLimit);
  if (!(v < kLimit)) return static_cast<int64_t>(kLimit);
  return static_cast<int64_t>(v);
}

inline VoxelKey VoxelKeyOf(const Eigen::Vector3d& p, double size) {
  return {VoxelIndexOf(p.x(), size), VoxelIndexOf(p.y(), size), VoxelIndexOf(p.z(), size)};
}

}  // namespace lvba
