#include "pipeline/chunk_merge.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "colmap_io/model_io.h"
#include "pipeline/chunk_extrinsic.h"
#include "geometry/timed_pose.h"
#include "util/error.h"
#include "util/nearest_in_time.h"

namespace lvba {
namespace {

struct ChunkRun {
  std::vector<Rigid3d> world_from_cam;  // per frame of the chunk, in plan order
  std::vector<double> exposures;
  std::vector<TimedPose> lidar;         // the chunk's LiDAR poses (input timestamps)
  Reconstruction model;                 // image id = chunk frame + 1
  std::map<image_t, size_t> frame_of_image;  // model image id -> camera frame of the dataset
};

ChunkRun ReadChunkRun(const std::string& dir, const Chunk& chunk) {
  ChunkRun run;
  run.model = ReadModel(dir + "/sparse/0");
  for (size_t i = 0; i < chunk.images.size(); ++i) {
    const Image* image = run.model.FindImageWithName(chunk.images[i]);
    if (image == nullptr) throw FormatError(dir + "/sparse/0: has no image " + chunk.images[i] + " of its chunk");
    run.world_from_cam.push_back(image->cam_from_world.Inverse());
    run.exposures.push_back(image->exposure);
    run.frame_of_image[image->image_id] = chunk.first + i;
  }
  run.lidar = ReadTumFile(dir + "/poses/lidar_poses.txt");
  return run;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

Rigid3d AverageAlignment(const std::vector<Rigid3d>& merged, const std::vector<Rigid3d>& chunk) {
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  Eigen::Quaterniond first;
  for (size_t i = 0; i < merged.size(); ++i) {
    Eigen::Quaterniond q = merged[i].rotation * chunk[i].rotation.inverse();
    if (i == 0) first = q;
    if (q.dot(first) < 0) q.coeffs() *= -1;
    sum += q.coeffs();
  }
  Rigid3d a;
  a.rotation = Eigen::Quaterniond(sum.normalized());
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < merged.size(); ++i) t += merged[i].translation - a.rotation * chunk[i].translation;
  a.translation = t / static_cast<double>(merged.size());
  return a;
}

std::string ChunkOverlapLimits::Check() const {
  if (!(max_translation_m > 0)) return "chunks.max_overlap_m must be > 0";
  if (!(max_rotation_deg > 0)) return "chunks.max_overlap_deg must be > 0";
  return "";
}

std::vector<std::string> ChunksPastOverlapLimits(const ChunkPlan& plan, const MergedChunks& merged,
                                                 const ChunkOverlapLimits& limits) {
  std::vector<std::string> bad;
  for (size_t k = 1; k < merged.chunks.size() && k < plan.chunks.size(); ++k) {
    const ChunkMergeInfo& m = merged.chunks[k];
    if (limits.Within(m.overlap_translation_m, m.overlap_rotation_deg)) continue;
    const Chunk& c = plan.chunks[k];
    const Chunk& previous = plan.chunks[k - 1];
    char line[512];
    std::snprintf(line, sizeof(line),
                  "chunk %zu (frames %zu..%zu) disagrees with chunk %zu in their overlap (frames %zu..%zu) by %.3f m / "
                  "%.3f deg after alignment, past chunks.max_overlap_m %.3f / chunks.max_overlap_deg %.3f: look at the "
                  "input poses and scans of frames %zu..%zu",
                  k, c.first, c.last - 1, k - 1, c.first, previous.last - 1, m.overlap_translation_m, m.overlap_rotation_deg,
                  limits.max_translation_m, limits.max_rotation_deg, c.first, c.last - 1);
    bad.push_back(line);
  }
  return bad;
}

const Rigid3d& ChunkPlacement::At(double time) const {
  size_t piece = 0;
  while (piece + 1 < start_times.size() && start_times[piece + 1] <= time) ++piece;
  return merged_from_chunk[piece];
}

MergedChunks MergeChunks(const Dataset& d, const ChunkPlan& plan, const std::vector<std::string>& run_dirs,
                         const std::vector<ChunkPlacement>& placements) {
  const size_t n = d.camera_frames.size();
  if (plan.chunks.back().last != n) {
    throw FormatError("chunk plan covers " + std::to_string(plan.chunks.back().last) + " camera frames but the dataset " +
                      d.root + " has " + std::to_string(n) + " (load it with the plan's frame options)");
  }
  for (const Chunk& c : plan.chunks) {
    for (size_t i = c.first; i < c.last; ++i) {
      if (d.camera_frames[i].name != c.images[i - c.first]) {
        throw FormatError("chunk plan: frame " + std::to_string(i) + " is " + c.images[i - c.first] + " but the dataset has " +
                          d.camera_frames[i].name);
      }
    }
  }
  if (run_dirs.size() != plan.chunks.size()) throw OptionError("one run folder per chunk is needed");
  if (!placements.empty() && placements.size() != plan.chunks.size()) throw OptionError("one placement per chunk is needed");
  const std::vector<size_t> owner = FrameOwners(plan, RigShotsOfFrames(d));
  const auto time_of_frame = [&](size_t i) { return d.camera_frames[i].timestamp; };

  MergedChunks merged;
  merged.world_from_cam.resize(n);
  merged.exposures.assign(n, 1.0);
  // Placed by the hierarchy, the chunks' cameras also share one extrinsic correction.
  if (!placements.empty()) merged.extrinsic = MeanChunkExtrinsic(d, plan, run_dirs);
  std::vector<ChunkRun> runs;
  for (size_t k = 0; k < plan.chunks.size(); ++k) {
    const Chunk& c = plan.chunks[k];
    runs.push_back(ReadChunkRun(run_dirs[k], c));
    ChunkRun& run = runs.back();
    if (!placements.empty()) {
      for (Rigid3d& world_from_cam : run.world_from_cam) world_from_cam = world_from_cam * merged.extrinsic->camera_fix[k];
    }
    ChunkMergeInfo info;
    if (!placements.empty()) info.placement = placements[k];
    if (k > 0) {
      // Overlap frames [c.first, previous.last), whose merged poses the previous chunk set.
      const ChunkRun& prev = runs[k - 1];
      const Chunk& pc = plan.chunks[k - 1];
      const ChunkMergeInfo& prev_info = merged.chunks[k - 1];
      std::vector<Rigid3d> target, mine;
      std::vector<double> ratios;
      for (size_t i = c.first; i < pc.last; ++i) {
        target.push_back(prev_info.placement.At(time_of_frame(i)) * prev.world_from_cam[i - pc.first]);
        mine.push_back(run.world_from_cam[i - c.first]);
        ratios.push_back(prev_info.exposure_scale * prev.exposures[i - pc.first] / run.exposures[i - c.first]);
      }
      if (placements.empty()) info.placement.merged_from_chunk = {AverageAlignment(target, mine)};
      info.exposure_scale = Median(ratios);
      std::vector<double> dt, dr;
      for (size_t i = 0; i < target.size(); ++i) {
        const Rigid3d aligned = info.placement.At(time_of_frame(c.first + i)) * mine[i];
        dt.push_back(TranslationDifference(aligned, target[i]));
        dr.push_back(RotationDifferenceDeg(aligned.rotation, target[i].rotation));
      }
      info.overlap_translation_m = Median(dt);
      info.overlap_rotation_deg = Median(dr);
    }
    info.merged_from_chunk = info.placement.merged_from_chunk.front();
    for (size_t i = c.first; i < c.last; ++i) {
      if (owner[i] != k) continue;
      merged.world_from_cam[i] = info.placement.At(time_of_frame(i)) * run.world_from_cam[i - c.first];
      merged.exposures[i] = info.exposure_scale * run.exposures[i - c.first];
    }
    merged.chunks.push_back(info);
  }

  // LiDAR frames: from the owner of the nearest camera frame (else any chunk that has the frame).
  auto camera_time = [](const CameraFrame& f) { return f.timestamp; };
  auto lidar_time = [](const TimedPose& p) { return p.timestamp; };
  for (const LidarFrame& lf : d.lidar_frames) {
    const size_t nearest = NearestInTime(d.camera_frames, lf.timestamp, camera_time);
    std::vector<size_t> order = {owner[nearest]};
    for (size_t k = 0; k < runs.size(); ++k) {
      if (k != owner[nearest]) order.push_back(k);
    }
    Rigid3d pose = lf.world_from_lidar;
    for (size_t k : order) {
      const auto& poses = runs[k].lidar;  // ReadTumFile guarantees increasing timestamps
      if (poses.empty()) continue;
      const TimedPose& p = poses[NearestInTime(poses, lf.timestamp, lidar_time)];
      if (std::abs(p.timestamp - lf.timestamp) < 1e-6) {
        pose = merged.chunks[k].placement.At(lf.timestamp) * p.world_from_sensor;
        break;
      }
    }
    merged.world_from_lidar.push_back(pose);
  }

  // Scene points of the owned reference frames, re-observed with the merged poses.
  for (const RigCamera& c : d.rig.cameras) merged.scene.AddCamera(c.camera);
  for (size_t i = 0; i < n; ++i) {
    Image image;
    image.image_id = static_cast<image_t>(i);
    image.name = d.camera_frames[i].name;
    image.camera_id = d.CameraOf(i).camera.camera_id;
    image.cam_from_world = merged.world_from_cam[i].Inverse();
    image.exposure = merged.exposures[i];
    merged.scene.AddImage(image);
  }
  for (size_t k = 0; k < runs.size(); ++k) {
    for (const auto& [pid, point] : runs[k].model.Points3D()) {
      if (point.track.empty()) continue;
      const size_t ref = runs[k].frame_of_image.at(point.track.front().image_id);
      if (owner[ref] != k) continue;
      // Moved with the piece of the chunk its reference frame is in.
      const Rigid3d& a = merged.chunks[k].placement.At(time_of_frame(ref));
      Point3D p = point;
      p.xyz = a * point.xyz;
      if (point.normal) p.normal = a.rotation * *point.normal;
      p.track.clear();
      for (const TrackElement& el : point.track) {
        const image_t frame = static_cast<image_t>(runs[k].frame_of_image.at(el.image_id));
        Image& image = merged.scene.GetImage(frame);
        Point2D p2;
        p2.xy = merged.scene.GetCamera(image.camera_id).ImgFromCam(image.cam_from_world * p.xyz);
        p.track.push_back({frame, static_cast<point2D_t>(image.points2D.size())});
        image.points2D.push_back(p2);
      }
      merged.scene.AddPoint3D(p);
      ++merged.chunks[k].points3D;
    }
  }
  return merged;
}

}  // namespace lvba
