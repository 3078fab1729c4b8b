#include "pipeline/map_output.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <unordered_map>
#include <unordered_set>

#include "evaluation/eval_dump.h"
#include "evaluation/shot_windows.h"
#include "geometry/voxel_key.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace lvba {

namespace fs = std::filesystem;

namespace {

// Normal of the plane point in each voxel of the radiance map's grid, where there is one.
std::vector<Eigen::Vector3f> MapNormals(const RadianceMap& map, const std::vector<PlanePoint>* plane_points,
                                        double voxel_size) {
  std::vector<Eigen::Vector3f> normals(map.Size(), Eigen::Vector3f::Zero());
  if (plane_points == nullptr) return normals;
  std::unordered_map<VoxelKey, Eigen::Vector3f, VoxelKeyHash> by_voxel;
  for (const PlanePoint& p : *plane_points) by_voxel.emplace(VoxelKeyOf(p.xyz, voxel_size), p.normal.cast<float>());
  for (size_t i = 0; i < map.Size(); ++i) {
    auto it = by_voxel.find(VoxelKeyOf(map.xyz[i].cast<double>(), voxel_size));
    if (it != by_voxel.end()) normals[i] = it->second;
  }
  return normals;
}

// ASCII PCD with PCL's packed rgb float, readable by pcl_viewer and CloudCompare.
std::string PcdHeader(size_t points) {
  return "# .PCD v0.7 - lvba coloured map\nVERSION 0.7\nFIELDS x y z rgb normal_x normal_y normal_z\n"
         "SIZE 4 4 4 4 4 4 4\nTYPE F F F U F F F\nCOUNT 1 1 1 1 1 1 1\nWIDTH " +
         std::to_string(points) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) + "\nDATA ascii\n";
}

void WritePcdRecord(std::ostream& s, const RadianceMap& map, size_t i, const std::vector<Eigen::Vector3f>& normals) {
  const uint32_t rgb = (uint32_t(ToByte(map.radiance[i][0])) << 16) | (uint32_t(ToByte(map.radiance[i][1])) << 8) |
                       uint32_t(ToByte(map.radiance[i][2]));
  s << map.xyz[i].x() << " " << map.xyz[i].y() << " " << map.xyz[i].z() << " " << rgb << " " << normals[i].x() << " "
    << normals[i].y() << " " << normals[i].z() << "\n";
}

void WriteMapPcd(const std::string& path, const RadianceMap& map, const std::vector<Eigen::Vector3f>& normals) {
  AtomicFile file(path, false);
  std::ostream& s = file.stream();
  s << PcdHeader(map.Size()) << std::setprecision(9);
  for (size_t i = 0; i < map.Size(); ++i) WritePcdRecord(s, map, i, normals);
  file.Commit();
}

// A header, then a body written to a file of its own beforehand, into `path` atomically; the
// body's file is removed.
void WriteHeaderAndBody(const std::string& path, const std::string& header, const std::string& body_path) {
  {
    AtomicFile file(path);
    file.stream() << header;
    std::ifstream body(body_path, std::ios::binary);
    if (!body) throw IoError(body_path + ": cannot read the map written window by window");
    file.stream() << body.rdbuf();
    file.Commit();
  }
  std::error_code ec;
  fs::remove(body_path, ec);
}

RunMap WriteMapInWindows(const RunProducts& p, const EvaluationInput& input, const std::string& dir) {
  size_t windows = 0;
  ForEachShotWindow(input, p.map_window_shots, [&](const EvaluationInput&) { ++windows; });
  const std::string ply_body = dir + "/.map_rgb.ply.body", pcd_body = dir + "/.map_rgb.pcd.body";
  std::ofstream ply(ply_body, std::ios::binary), pcd;
  if (p.write_pcd) pcd.open(pcd_body), pcd << std::setprecision(9);
  RunMap result;
  auto thinned = std::make_shared<RadianceMap>();
  size_t stride = 0;
  std::unordered_set<VoxelKey, VoxelKeyHash> previous, current;
  ForEachShotWindow(input, p.map_window_shots, [&](const EvaluationInput& w) {
    const RadianceMap map = BuildRadianceMap(*w.dataset, w.world_from_lidar, w.world_from_cam, w.exposures, w.evaluated, p.map);
    const std::vector<Eigen::Vector3f> normals = MapNormals(map, p.plane_points, p.map.voxel_size);
    size_t kept = 0;
    for (size_t i = 0; i < map.Size(); ++i) {
      const VoxelKey key = VoxelKeyOf(map.xyz[i].cast<double>(), p.map.voxel_size);
      current.insert(key);
      if (previous.count(key) > 0) continue;
      WriteRadianceMapPlyRecord(ply, map, i, &normals);
      if (p.write_pcd) WritePcdRecord(pcd, map, i, normals);
      // About init_points over the drive, from the first window's size.
      if (stride == 0) {
        stride = std::max<size_t>(1, static_cast<size_t>(std::ceil(double(map.Size()) * windows /
                                                                   std::max(p.trainer.init_points, 1))));
      }
      if (kept % stride == 0) thinned->xyz.push_back(map.xyz[i]), thinned->radiance.push_back(map.radiance[i]);
      ++kept;
    }
    result.points += kept;
    previous.swap(current);
    current.clear();
  });
  ply.close();
  if (!ply) throw IoError(ply_body + ": cannot write the map (disk full?)");
  WriteHeaderAndBody(dir + "/map_rgb.ply", RadianceMapPlyHeader(result.points, true), ply_body);
  if (p.write_pcd) {
    pcd.close();
    if (!pcd) throw IoError(pcd_body + ": cannot write the map (disk full?)");
    WriteHeaderAndBody(dir + "/map_rgb.pcd", PcdHeader(result.points), pcd_body);
  }
  result.for_trainers = thinned;
  return result;
}

}  // namespace

RunMap WriteRunMap(const RunProducts& p, const std::string& dir) {
  const Dataset& d = *p.dataset;
  EvaluationInput input = InputFromDataset(d);
  input.world_from_cam = p.world_from_cam;
  input.exposures = p.exposures;
  input.world_from_lidar = p.world_from_lidar;
  if (!p.radiance_map && NeedsShotWindows(input, p.map_window_shots)) return WriteMapInWindows(p, input, dir);
  RunMap result;
  result.for_trainers =
      p.radiance_map ? p.radiance_map
                     : std::make_shared<const RadianceMap>(BuildRadianceMap(d, p.world_from_lidar, p.world_from_cam,
                                                                            p.exposures, input.evaluated, p.map));
  const RadianceMap& map = *result.for_trainers;
  const std::vector<Eigen::Vector3f> normals = MapNormals(map, p.plane_points, p.map.voxel_size);
  WriteRadianceMapPly(dir + "/map_rgb.ply", map, &normals);
  if (p.write_pcd) WriteMapPcd(dir + "/map_rgb.pcd", map, normals);
  result.points = map.Size();
  return result;
}

}  // namespace lvba
