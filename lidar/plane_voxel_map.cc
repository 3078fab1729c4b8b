#include "lidar/plane_voxel_map.h"

#include "geometry/voxel_key.h"
#include "util/parallel_for.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

namespace lvba {
namespace {

struct PointRef {
  uint32_t scan, index;
};

void Cut(const std::vector<std::vector<Eigen::Vector3d>>& scans,
         const std::vector<Eigen::Vector3d>& world_points_flat, const std::vector<size_t>& offsets,
         std::vector<PointRef> refs, const Eigen::Vector3d& center, double size, int layer,
         const PlaneVoxelOptions& options, std::vector<PlaneVoxel>* out) {
  if (static_cast<int>(refs.size()) < options.min_points) return;
  PointCluster merged;
  for (const PointRef& r : refs) merged.Add(world_points_flat[offsets[r.scan] + r.index]);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(merged.Covariance(), Eigen::EigenvaluesOnly);
  const Eigen::Vector3d l = eig.eigenvalues();
  const bool plane = l[0] < options.plane_eigen_ratio * l[1] &&
                     l[0] < options.plane_max_thickness * options.plane_max_thickness;
  if (plane) {
    PlaneVoxel voxel;
    voxel.center = center;
    voxel.size = size;
    std::map<uint32_t, std::vector<uint32_t>> by_scan;
    for (const PointRef& r : refs) by_scan[r.scan].push_back(r.index);
    if (static_cast<int>(by_scan.size()) < options.min_scans) return;
    for (auto& [scan, indices] : by_scan) {
      PointCluster c;
      for (uint32_t i : indices) c.Add(scans[scan][i]);
      voxel.scans.push_back(scan);
      voxel.local.push_back(c);
      voxel.points.push_back(std::move(indices));
    }
    out->push_back(std::move(voxel));
    return;
  }
  if (layer >= options.max_layers) return;
  std::vector<PointRef> children[8];
  for (const PointRef& r : refs) {
    const Eigen::Vector3d& p = world_points_flat[offsets[r.scan] + r.index];
    const int octant = (p.x() > center.x()) | ((p.y() > center.y()) << 1) | ((p.z() > center.z()) << 2);
    children[octant].push_back(r);
  }
  refs.clear();
  refs.shrink_to_fit();
  const double quarter = size / 4;
  for (int o = 0; o < 8; ++o) {
    const Eigen::Vector3d c = center + quarter * Eigen::Vector3d(o & 1 ? 1 : -1, o & 2 ? 1 : -1, o & 4 ? 1 : -1);
    Cut(scans, world_points_flat, offsets, std::move(children[o]), c, size / 2, layer + 1, options, out);
  }
}

}  // namespace

std::string PlaneVoxelOptions::Check() const {
  if (!(root_voxel_size > 0)) return "root_voxel_size must be positive";
  if (max_layers < 0 || max_layers > 8) return "max_layers must be in [0, 8]";
  if (min_points < 4) return "min_points must be >= 4";
  if (!(plane_eigen_ratio > 0 && plane_eigen_ratio < 1)) return "plane_eigen_ratio must be in (0, 1)";
  if (!(plane_max_thickness > 0)) return "plane_max_thickness must be positive";
  if (min_scans < 1) return "min_scans must be >= 1";
  return "";
}

std::vector<PlaneVoxel> BuildPlaneVoxels(const std::vector<std::vector<Eigen::Vector3d>>& scans,
                                         const std::vector<Rigid3d>& world_from_scan, const PlaneVoxelOptions& options) {
  std::vector<size_t> offsets(scans.size() + 1, 0);
  for (size_t j = 0; j < scans.size(); ++j) offsets[j + 1] = offsets[j] + scans[j].size();
  std::vector<Eigen::Vector3d> world(offsets.back());
  std::unordered_map<VoxelKey, std::vector<PointRef>, VoxelKeyHash> roots;
  for (size_t j = 0; j < scans.size(); ++j) {
    for (size_t i = 0; i < scans[j].size(); ++i) {
      const Eigen::Vector3d p = world_from_scan[j] * scans[j][i];
      world[offsets[j] + i] = p;
      roots[VoxelKeyOf(p, options.root_voxel_size)].push_back({uint32_t(j), uint32_t(i)});
    }
  }
  // Sorted keys: the voxel list (and so the BA's summation order) is deterministic.
  std::vector<std::pair<VoxelKey, std::vector<PointRef>>> sorted(std::make_move_iterator(roots.begin()),
                                                           std::make_move_iterator(roots.end()));
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::vector<PlaneVoxel>> per_root(sorted.size());
  ParallelFor(static_cast<long>(sorted.size()), [&](long r) {
    const VoxelKey& k = sorted[r].first;
    const Eigen::Vector3d center = (Eigen::Vector3d(k.x, k.y, k.z) + Eigen::Vector3d::Constant(0.5)) * options.root_voxel_size;
    Cut(scans, world, offsets, std::move(sorted[r].second), center, options.root_voxel_size, 0, options,
        &per_root[r]);
  }, 64);
  std::vector<PlaneVoxel> out;
  for (auto& v : per_root) {
    for (auto& voxel : v) out.push_back(std::move(voxel));
  }
  return out;
}

std::vector<Eigen::Vector3d> DownsampleVoxelGrid(const std::vector<Eigen::Vector3d>& points, double cell) {
  std::unordered_map<VoxelKey, std::pair<Eigen::Vector3d, int>, VoxelKeyHash> cells;
  std::vector<VoxelKey> order;
  for (const Eigen::Vector3d& p : points) {
    const VoxelKey k = VoxelKeyOf(p, cell);
    auto [it, inserted] = cells.try_emplace(k, Eigen::Vector3d::Zero(), 0);
    if (inserted) order.push_back(k);
    it->second.first += p;
    it->second.second += 1;
  }
  std::vector<Eigen::Vector3d> out;
  out.reserve(order.size());
  for (const VoxelKey& k : order) {
    const auto& [sum, count] = cells.at(k);
    out.push_back(sum / count);
  }
  return out;
}

}  // namespace lvba
