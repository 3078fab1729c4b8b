#include "lidar/plane_points.h"

#include "geometry/voxel_key.h"
#include "util/atomic_file.h"
#include "util/parallel_for.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

namespace lvba {

std::vector<PlanePoint> ExtractPlanePoints(const std::vector<PlaneVoxel>& voxels,
                                           const std::vector<std::vector<Eigen::Vector3d>>& scans,
                                           const std::vector<Rigid3d>& world_from_scan, double spacing) {
  std::vector<std::vector<PlanePoint>> per_voxel(voxels.size());
  ParallelFor(static_cast<long>(voxels.size()), [&](long v) {
    const PlaneVoxel& voxel = voxels[v];
    PointCluster merged;
    Eigen::Vector3d sensors = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < voxel.scans.size(); ++k) {
      merged += voxel.local[k].Transformed(world_from_scan[voxel.scans[k]]);
      sensors += world_from_scan[voxel.scans[k]].translation;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(merged.Covariance());
    Eigen::Vector3d normal = eig.eigenvectors().col(0);
    if (normal.dot(sensors / voxel.scans.size() - merged.Mean()) < 0) normal = -normal;
    struct Cell {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int count = 0;
      std::set<uint32_t> scans;
    };
    std::map<VoxelKey, Cell> cells;
    for (size_t k = 0; k < voxel.scans.size(); ++k) {
      const uint32_t scan = voxel.scans[k];
      for (uint32_t i : voxel.points[k]) {
        const Eigen::Vector3d p = world_from_scan[scan] * scans[scan][i];
        Cell& c = cells[VoxelKeyOf(p, spacing)];
        c.sum += p;
        ++c.count;
        c.scans.insert(scan);
      }
    }
    for (const auto& [key, c] : cells) {
      PlanePoint point;
      const Eigen::Vector3d centroid = c.sum / c.count;
      // On the plane: the cell centroid projected along the normal through the voxel mean.
      point.xyz = centroid - normal * normal.dot(centroid - merged.Mean());
      point.normal = normal;
      point.scans.assign(c.scans.begin(), c.scans.end());
      per_voxel[v].push_back(std::move(point));
    }
  }, 16);
  std::vector<PlanePoint> out;
  for (auto& points : per_voxel) {
    for (auto& p : points) out.push_back(std::move(p));
  }
  return out;
}

void WritePlanePointsPly(const std::string& path, const std::vector<PlanePoint>& points) {
  AtomicFile file(path);
  std::ostream& s = file.stream();
  s << "ply\nformat binary_little_endian 1.0\ncomment lvba LiDAR BA plane points\nelement vertex " << points.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
    << "end_header\n";
  for (const PlanePoint& p : points) {
    const float v[6] = {float(p.xyz.x()), float(p.xyz.y()), float(p.xyz.z()), float(p.normal.x()), float(p.normal.y()), float(p.normal.z())};
    s.write(reinterpret_cast<const char*>(v), sizeof(v));
  }
  file.Commit();
}

}  // namespace lvba
