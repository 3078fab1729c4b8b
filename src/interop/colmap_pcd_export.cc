#include "interop/colmap_pcd_export.h"

#include <Eigen/Eigenvalues>

#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <map>
#include <unordered_map>

#include "geometry/voxel_key.h"
#include "dataset/frame_scan.h"
#include "util/atomic_directory.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/progress.h"
#include "util/parallel_for.h"

namespace lvba {

namespace fs = std::filesystem;

std::string ColmapPcdExportOptions::Check() const {
  if (!(voxel_size > 0) || !(normal_radius > voxel_size)) return "need 0 < voxel_size < normal_radius";
  if (min_neighbours < 3) return "min_neighbours must be >= 3";
  if (!(min_range >= 0 && max_range > min_range)) return "need 0 <= min_range < max_range";
  return "";
}

namespace {

struct Cell {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sensor_sum = Eigen::Vector3d::Zero();
  size_t count = 0;
};

struct MapPoint {
  Eigen::Vector3d xyz, sensor;
};

std::vector<MapPoint> VoxelCentroids(const Dataset& d, const std::vector<Rigid3d>& world_from_lidar,
                                     const ColmapPcdExportOptions& o) {
  std::map<VoxelKey, Cell> cells;  // ordered: the output does not depend on threads or hashing
  Progress progress("export-colmap-pcd: scans", d.lidar_frames.size());
  for (size_t j = 0; j < d.lidar_frames.size(); ++j) {
    const ScanReadResult scan = ReadFrameScan(d.lidar_frames[j]);
    const Eigen::Vector3d sensor = world_from_lidar[j].translation;
    for (const LidarPoint& p : scan.points) {
      const double r = p.Position().norm();
      if (r < o.min_range || r > o.max_range) continue;
      const Eigen::Vector3d w = world_from_lidar[j] * p.Position();
      Cell& c = cells[VoxelKeyOf(w, o.voxel_size)];
      c.sum += w, c.sensor_sum += sensor, ++c.count;
    }
    progress.Tick();
  }
  std::vector<MapPoint> points;
  points.reserve(cells.size());
  for (const auto& [key, c] : cells) points.push_back({c.sum / double(c.count), c.sensor_sum / double(c.count)});
  return points;
}

// PCA normal per point from its neighbours within the radius; zero where there are too few.
std::vector<Eigen::Vector3d> PcaNormals(const std::vector<MapPoint>& points, const ColmapPcdExportOptions& o) {
  std::unordered_map<VoxelKey, std::vector<uint32_t>, VoxelKeyHash> grid;
  for (size_t k = 0; k < points.size(); ++k) grid[VoxelKeyOf(points[k].xyz, o.normal_radius)].push_back(uint32_t(k));
  std::vector<Eigen::Vector3d> normals(points.size(), Eigen::Vector3d::Zero());
  const double r2 = o.normal_radius * o.normal_radius;
  ParallelFor(static_cast<long>(points.size()), [&](long k) {
    const Eigen::Vector3d& p = points[k].xyz;
    const VoxelKey c = VoxelKeyOf(p, o.normal_radius);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    int n = 0;
    for (int64_t dz = -1; dz <= 1; ++dz)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dx = -1; dx <= 1; ++dx) {
          auto it = grid.find({c.x + dx, c.y + dy, c.z + dz});
          if (it == grid.end()) continue;
          for (uint32_t m : it->second) {
            const Eigen::Vector3d q = points[m].xyz - p;  // relative: no loss of precision far out
            if (q.squaredNorm() > r2) continue;
            mean += q, outer += q * q.transpose(), ++n;
          }
        }
    if (n < o.min_neighbours) return;
    mean /= n;
    const Eigen::Matrix3d cov = outer / n - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d normal = eig.eigenvectors().col(0);
    if (normal.dot(points[k].sensor - p) < 0) normal = -normal;
    normals[k] = normal;
  }, 1024);
  return normals;
}

void WriteMapPly(const std::string& path, const std::vector<MapPoint>& points, const std::vector<Eigen::Vector3d>& normals,
                 const Rigid3d& map_from_world, size_t kept) {
  AtomicFile file(path);
  std::ostream& s = file.stream();
  s << "ply\nformat binary_little_endian 1.0\ncomment lvba LiDAR map for Colmap-PCD (x front, y left, z up)\n"
    << "element vertex " << kept << "\nproperty float x\nproperty float y\nproperty float z\n"
    << "property float normal_x\nproperty float normal_y\nproperty float normal_z\nend_header\n";
  for (size_t k = 0; k < points.size(); ++k) {
    if (normals[k].isZero()) continue;
    const Eigen::Vector3f p = (map_from_world * points[k].xyz).cast<float>();
    const Eigen::Vector3f n = (map_from_world.rotation * normals[k]).cast<float>();
    const float v[6] = {p.x(), p.y(), p.z(), n.x(), n.y(), n.z()};
    s.write(reinterpret_cast<const char*>(v), sizeof(v));
  }
  file.Commit();
}

}  // namespace

ColmapPcdExportSummary ExportColmapPcd(const Dataset& d, const std::vector<Rigid3d>& world_from_lidar,
                                       const ColmapPcdExportOptions& o, const std::string& out_dir,
                                       bool overwrite) {
  const std::string problem = o.Check();
  if (!problem.empty()) throw OptionError(problem);
  if (d.rig.cameras.size() > 1) {
    throw OptionError("export-colmap-pcd: Colmap-PCD takes one camera (its feature extractor runs with single_camera 1); "
                      "export one camera of the rig (e.g. --cameras 2)");
  }
  AtomicDirectory out(out_dir, {"export-colmap-pcd", overwrite, DatasetInputPaths(d)});
  const Rigid3d map_from_world = ColmapPcdMapFromWorld(d);
  const std::vector<MapPoint> points = VoxelCentroids(d, world_from_lidar, o);
  const std::vector<Eigen::Vector3d> normals = PcaNormals(points, o);
  ColmapPcdExportSummary summary;
  for (const Eigen::Vector3d& n : normals) summary.map_points += n.isZero() ? 0 : 1;
  WriteMapPly(out.path() + "/map.ply", points, normals, map_from_world, summary.map_points);

  fs::create_directories(out.path() + "/images");
  for (const CameraFrame& f : d.camera_frames) {
    std::error_code ec;
    const fs::path link = out.path() + "/images/" + f.name;
    fs::create_directories(link.parent_path(), ec);
    fs::create_symlink(fs::absolute(f.image_path), link, ec);
    if (ec) throw IoError(link.string() + ": cannot link to " + f.image_path + " (" + ec.message() + ")");
  }
  const Eigen::Matrix3d k = d.rig.cameras[0].camera.CalibrationMatrix();
  {
    AtomicFile file(out.path() + "/camera.txt", false);
    file.stream() << std::setprecision(17) << "OPENCV " << d.rig.cameras[0].camera.width << " " << d.rig.cameras[0].camera.height << " "
                  << k(0, 0) << " " << k(1, 1) << " " << k(0, 2) << " " << k(1, 2) << " 0 0 0 0\n";
    file.Commit();
  }
  Eigen::Matrix3d map_from_body;
  MapBodyFromWorldFromCam(map_from_world, d.camera_frames.front().world_from_cam, &map_from_body, &summary.init_position);
  summary.init_rotation = RollPitchYawFromRotation(map_from_body);
  {
    AtomicFile file(out.path() + "/mapper_options.txt", false);
    std::ostream& s = file.stream();
    // The init pose goes to the mapper's init_image_id1 (src/sfm/incremental_mapper.cc,
    // RegisterInitialImagePairByDepthProj); Colmap-PCD's default id1 is 1 already, written out so
    // that the file says which image the pose is for (image 1: the first name, our first frame).
    s << "--Mapper.init_image_id1 1\n--Mapper.init_image_id2 2\n";
    s << std::setprecision(10) << "--Mapper.init_image_x " << summary.init_position.x() << "\n--Mapper.init_image_y "
      << summary.init_position.y() << "\n--Mapper.init_image_z " << summary.init_position.z()
      << "\n--Mapper.init_image_roll " << summary.init_rotation.roll * 180 / M_PI << "\n--Mapper.init_image_pitch "
      << summary.init_rotation.pitch * 180 / M_PI << "\n--Mapper.init_image_yaw " << summary.init_rotation.yaw * 180 / M_PI
      << "\n";
    file.Commit();
  }
  {
    AtomicFile file(out.path() + "/map_from_world.txt", false);
    const Eigen::Matrix4d m = map_from_world.ToMatrix4d();
    file.stream() << std::setprecision(17);
    for (int r = 0; r < 4; ++r) file.stream() << m(r, 0) << " " << m(r, 1) << " " << m(r, 2) << " " << m(r, 3) << "\n";
    file.Commit();
  }
  out.Commit();
  return summary;
}

}  // namespace lvba
