#include "evaluation/radiance_map.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "geometry/voxel_key.h"
#include "dataset/frame_cache.h"
#include "util/progress.h"
#include "util/parallel_for.h"

namespace lvba {
namespace {

constexpr int kShards = 16;  // the merge's parallel key shards

struct ColouredPoint {
  VoxelKey key;
  int shard;  // VoxelKeyHash of key, modulo kShards
  Eigen::Vector3d xyz;
  Eigen::Vector3d radiance;
};

}  // namespace

std::string RadianceMapOptions::Check() const {
  if (!(voxel_size > 0)) return "voxel_size must be positive";
  if (!(min_depth >= 0)) return "min_depth must be >= 0";
  if (!(min_range >= 0)) return "min_range must be >= 0";
  if (!(max_range == 0 || max_range > min_range)) return "max_range must be 0 (no limit) or above min_range";
  if (batch_scans < 1) return "batch_scans must be >= 1";
  return "";
}

RadianceMap BuildRadianceMap(const Dataset& dataset, const std::vector<Rigid3d>& world_from_lidar,
                             const std::vector<Rigid3d>& world_from_cam, const std::vector<double>& exposures,
                             const std::vector<bool>& use_camera, const RadianceMapOptions& options) {
  const std::vector<std::vector<size_t>> shots = NearestShotImagesOfScans(dataset, use_camera);
  const int n = static_cast<int>(dataset.lidar_frames.size());
  // The voxels are split into shards by key, one hash map each, merged in parallel. Scans are
  // coloured a batch at a time and merged into the shards in scan order, so every voxel sums its
  // points in scan order (the map does not depend on the thread schedule or the batch size) and
  // the coloured points of only one batch are held: for the whole drive at once they were 64 bytes
  // a point, 5.4 GB at 2,000 frames, where the map is 24 bytes a voxel.
  struct Accumulator {
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), radiance = Eigen::Vector3d::Zero();
    int count = 0;
  };
  std::vector<std::unordered_map<VoxelKey, Accumulator, VoxelKeyHash>> shards(kShards);
  const int batch = options.batch_scans;
  std::vector<std::vector<ColouredPoint>> per_scan(std::min(n, batch));
  Progress progress("eval: colourise scans", n);
  for (int first = 0; first < n; first += batch) {
    const int count = std::min(batch, n - first);
    ParallelFor(count, [&](int b) {
      const int s = first + b;
      // The nearest shot's images (one per rig camera); a point takes its colour from the first
      // camera, in rig order, whose image it falls in.
      const std::vector<size_t>& shot = shots[s];
      std::vector<std::shared_ptr<const ImageRgb8>> images;
      std::vector<Rigid3d> cam_from_lidar;
      for (size_t c : shot) {
        images.push_back(ReadCameraImage(dataset, c));
        cam_from_lidar.push_back(world_from_cam[c].Inverse() * world_from_lidar[s]);
      }
      const std::shared_ptr<const ScanReadResult> read = ReadLidarScan(dataset, s);
      const Scan& scan = read->points;
      std::vector<ColouredPoint>& out = per_scan[b];
      out.clear();
      const double min_range2 = options.min_range * options.min_range;
      const double max_range2 = options.max_range > 0 ? options.max_range * options.max_range : HUGE_VAL;
      for (const LidarPoint& p : scan) {
        const double range2 = p.Position().squaredNorm();
        if (range2 < min_range2 || range2 > max_range2) continue;
        Eigen::Vector3f rgb;
        size_t seen = shot.size();
        for (size_t k = 0; k < shot.size() && seen == shot.size(); ++k) {
          const Eigen::Vector3d pc = cam_from_lidar[k] * p.Position();
          if (pc.z() < options.min_depth) continue;
          const Eigen::Vector2d px = dataset.CameraOf(shot[k]).camera.ImgFromCam(pc);
          if (SampleBilinear(*images[k], px.x(), px.y(), &rgb)) seen = k;
        }
        if (seen == shot.size()) continue;
        const size_t c = shot[seen];
        const Eigen::Vector3d world = world_from_lidar[s] * p.Position();
        const VoxelKey key = VoxelKeyOf(world, options.voxel_size);
        out.push_back({key, static_cast<int>(VoxelKeyHash()(key) % kShards), world, rgb.cast<double>() / exposures[c]});
      }
      progress.Tick();
    });
    ParallelFor(kShards, [&](int shard) {
      auto& voxels = shards[shard];
      for (int b = 0; b < count; ++b) {
        for (const ColouredPoint& p : per_scan[b]) {
          if (p.shard != shard) continue;
          Accumulator& a = voxels[p.key];
          a.xyz += p.xyz;
          a.radiance += p.radiance;
          ++a.count;
        }
      }
    });
  }
  per_scan.clear();
  per_scan.shrink_to_fit();
  std::vector<std::pair<VoxelKey, Accumulator>> sorted;
  size_t total = 0;
  for (const auto& shard : shards) total += shard.size();
  sorted.reserve(total);
  for (auto& shard : shards) {
    sorted.insert(sorted.end(), shard.begin(), shard.end());
    std::unordered_map<VoxelKey, Accumulator, VoxelKeyHash>().swap(shard);  // freed as it is copied
  }
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  RadianceMap map;
  map.xyz.reserve(sorted.size());
  map.radiance.reserve(sorted.size());
  for (const auto& [key, a] : sorted) {
    map.xyz.push_back((a.xyz / a.count).cast<float>());
    map.radiance.push_back((a.radiance / a.count).cast<float>());
  }
  return map;
}

}  // namespace lvba
