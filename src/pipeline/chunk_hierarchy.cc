#include "pipeline/chunk_hierarchy.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "dataset/frame_cache.h"
#include "geometry/timed_pose.h"
#include "lidar/lidar_ba.h"
#include "lidar/scan_io.h"
#include "pipeline/chunk_merge.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/hash.h"
#include "util/nearest_in_time.h"
#include "util/parallel_for.h"
#include "util/process_pool.h"
#include "util/progress.h"

namespace lvba {

namespace fs = std::filesystem;

namespace {

std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::string NodePath(const HierarchyInputs& in, size_t level, size_t node, const char* extension) {
  char name[64];
  std::snprintf(name, sizeof(name), "/level_%zu_node_%03zu.%s", level, node, extension);
  return in.dir + name;
}

std::vector<TimedPose> ChunkLidarPoses(const HierarchyInputs& in, size_t chunk) {
  return ReadTumFile(in.run_dirs[chunk] + "/poses/lidar_poses.txt");
}

// The bottom keyframes: each chunk cut into pieces of about keyframe_frames camera frames.
struct Segment {
  size_t chunk = 0, first = 0, last = 0;  // the chunk's LiDAR poses [first, last)
};

size_t PiecesOf(const Chunk& chunk, const HierarchyOptions& options) {
  return std::max<size_t>(1, static_cast<size_t>(std::lround(double(chunk.last - chunk.first) / options.keyframe_frames)));
}

// Piece s of a chunk holds its camera frames [first + s n / P, first + (s + 1) n / P) and the
// chunk's LiDAR frames from its first camera frame's time to the next piece's.
std::vector<Segment> Segments(const HierarchyInputs& in) {
  std::vector<Segment> segments;
  for (size_t k = 0; k < in.plan->chunks.size(); ++k) {
    const Chunk& c = in.plan->chunks[k];
    const std::vector<TimedPose> poses = ChunkLidarPoses(in, k);
    const size_t pieces = PiecesOf(c, in.hierarchy), n = c.last - c.first;
    size_t next = 0;
    for (size_t s = 0; s < pieces; ++s) {
      Segment segment{k, next, poses.size()};
      if (s + 1 < pieces) {
        const double end = in.dataset->camera_frames[c.first + (s + 1) * n / pieces].timestamp;
        while (next < poses.size() && poses[next].timestamp < end) ++next;
        segment.last = next;
      }
      next = segment.last;
      if (segment.first == segment.last) {
        throw FormatError(in.run_dirs[k] + "/poses/lidar_poses.txt: piece " + std::to_string(s) + " of chunk " +
                          std::to_string(k) + " has no LiDAR frame (raise chunks.keyframe_frames, now " +
                          std::to_string(in.hierarchy.keyframe_frames) + " camera frames)");
      }
      segments.push_back(segment);
    }
  }
  return segments;
}

// Chunk k's world -> the chained world (chunk 0's), for chunks 0..last-1: each chunk aligned to
// the one before over the LiDAR frames both hold (their timestamps).
std::vector<Rigid3d> ChainedChunkWorlds(const HierarchyInputs& in, size_t last) {
  std::vector<Rigid3d> chain(last);
  std::vector<TimedPose> previous;
  const auto time_of = [](const TimedPose& p) { return p.timestamp; };
  for (size_t k = 0; k < last; ++k) {
    std::vector<TimedPose> poses = ChunkLidarPoses(in, k);
    if (poses.empty()) throw FormatError(in.run_dirs[k] + "/poses/lidar_poses.txt: no LiDAR poses");
    if (k > 0) {
      std::vector<Rigid3d> target, mine;
      for (const TimedPose& p : poses) {
        const TimedPose& q = previous[NearestInTime(previous, p.timestamp, time_of)];
        if (std::abs(q.timestamp - p.timestamp) > 1e-6) continue;
        target.push_back(chain[k - 1] * q.world_from_sensor);
        mine.push_back(p.world_from_sensor);
      }
      // No shared LiDAR frame (an overlap shorter than the scan period): the chunk keeps the
      // world of the one before, its input world.
      chain[k] = target.empty() ? chain[k - 1] : AverageAlignment(target, mine);
    }
    previous = std::move(poses);
  }
  return chain;
}

// A piece of chunk k as a keyframe: its scans at the chunk's adjusted poses, in its first frame.
std::vector<Eigen::Vector3d> KeyframeCloud(const HierarchyInputs& in, const Segment& segment,
                                           const std::vector<TimedPose>& poses) {
  const Dataset& d = *in.dataset;
  const auto time_of = [](const LidarFrame& f) { return f.timestamp; };
  std::vector<size_t> frames;
  for (size_t i = segment.first; i < segment.last; ++i) {
    const size_t j = NearestInTime(d.lidar_frames, poses[i].timestamp, time_of);
    if (std::abs(d.lidar_frames[j].timestamp - poses[i].timestamp) > 1e-6) {
      throw FormatError(in.run_dirs[segment.chunk] + "/poses/lidar_poses.txt: a pose at time " +
                        std::to_string(poses[i].timestamp) + " has no LiDAR frame of the dataset " + d.root +
                        " (the run was made on another recording)");
    }
    frames.push_back(j);
  }
  const Rigid3d first_from_world = poses[segment.first].world_from_sensor.Inverse();
  std::vector<std::vector<Eigen::Vector3d>> moved(frames.size());
  ParallelFor(static_cast<long>(frames.size()), [&](long i) {
    const Rigid3d first_from_scan = first_from_world * poses[segment.first + i].world_from_sensor;
    moved[i] = FilteredScanPoints(*ReadLidarScan(d, frames[i]), in.lidar);
    for (Eigen::Vector3d& x : moved[i]) x = first_from_scan * x;
  });
  std::vector<Eigen::Vector3d> all;
  for (const auto& m : moved) all.insert(all.end(), m.begin(), m.end());
  return DownsampleVoxelGrid(all, in.hierarchy.keyframe_cell);
}

void WriteCloud(const std::string& path, const std::vector<Eigen::Vector3d>& points) {
  Scan scan(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    scan[i].x = static_cast<float>(points[i].x());
    scan[i].y = static_cast<float>(points[i].y());
    scan[i].z = static_cast<float>(points[i].z());
  }
  WriteScanBin(path, scan);
}

std::vector<Eigen::Vector3d> ReadCloud(const std::string& path) {
  std::vector<Eigen::Vector3d> points;
  for (const LidarPoint& p : ReadScan(path).points) points.push_back(p.Position());
  return points;
}

// A node's members' adjusted world poses; `expected` of them.
std::vector<Rigid3d> ReadNodePoses(const HierarchyInputs& in, size_t level, size_t node, size_t expected) {
  const std::string path = NodePath(in, level, node, "poses");
  std::vector<Rigid3d> poses;
  for (const TimedPose& p : ReadTumFileWithCount(path, expected, "members of its node")) poses.push_back(p.world_from_sensor);
  return poses;
}

}  // namespace

std::string HierarchyOptions::Check() const {
  if (window < 2) return "chunks.hierarchy_window must be at least 2";
  if (max_top < 2) return "chunks.hierarchy_top must be at least 2";
  if (!(keyframe_cell > 0)) return "chunks.keyframe_cell must be > 0";
  if (keyframe_frames < 1) return "chunks.keyframe_frames must be at least 1";
  return "";
}

size_t HierarchyKeyframes(const ChunkPlan& plan, const HierarchyOptions& options) {
  size_t keyframes = 0;
  for (const Chunk& c : plan.chunks) keyframes += PiecesOf(c, options);
  return keyframes;
}

HierarchyLevels PlanHierarchy(size_t keyframes, const HierarchyOptions& options) {
  HierarchyLevels levels;
  const size_t window = static_cast<size_t>(options.window);
  for (size_t n = keyframes; n > 1; n = levels.back().size()) {
    std::vector<std::pair<size_t, size_t>> level;
    if (n <= static_cast<size_t>(options.max_top)) {
      level.push_back({0, n});
    } else {
      for (size_t first = 0; first < n; first += window) level.push_back({first, std::min(first + window, n)});
      if (level.size() > 1 && 2 * (level.back().second - level.back().first) < window) {
        level[level.size() - 2].second = n;
        level.pop_back();
      }
    }
    levels.push_back(std::move(level));
  }
  return levels;
}

std::string HierarchyDir(const std::string& plan_dir) { return plan_dir + "/hierarchy"; }

std::string HierarchyNodeKey(const HierarchyInputs& in, size_t level, size_t node) {
  const std::vector<Segment> segments = Segments(in);
  const HierarchyLevels levels = PlanHierarchy(segments.size(), in.hierarchy);
  const auto [first, last] = levels.at(level - 1).at(node);
  std::string text = "lvba hierarchy node " + std::to_string(level) + " " + std::to_string(node) + "\n";
  const std::string self = SelfExecutable();
  std::error_code ec;
  text += self + " " + std::to_string(fs::file_size(self, ec)) + " " +
          std::to_string(fs::last_write_time(self, ec).time_since_epoch().count()) + "\n" + in.options_text + "\n";
  if (level == 1) {
    // The chain up to the window's last chunk; each chunk's own key (its dataset and options).
    for (size_t k = 0; k <= segments[last - 1].chunk; ++k) {
      text += Slurp(in.run_dirs[k] + "/poses/lidar_poses.txt") + Slurp(in.run_dirs[k] + ".done");
    }
  } else {
    for (size_t m = first; m < last; ++m) {
      text += Slurp(NodePath(in, level - 1, m, "poses")) + Slurp(NodePath(in, level - 1, m, "done"));
    }
  }
  return Fnv1a64Hex(text);
}

bool HierarchyNodeIsDone(const HierarchyInputs& in, size_t level, size_t node) {
  std::ifstream f(NodePath(in, level, node, "done"));
  std::string line;
  return f && std::getline(f, line) && line == HierarchyNodeKey(in, level, node) &&
         fs::is_regular_file(NodePath(in, level, node, "poses")) && fs::is_regular_file(NodePath(in, level, node, "bin"));
}

void RunHierarchyNode(const HierarchyInputs& in, size_t level, size_t node) {
  const std::vector<Segment> segments = Segments(in);
  const HierarchyLevels levels = PlanHierarchy(segments.size(), in.hierarchy);
  if (level < 1 || level > levels.size() || node >= levels[level - 1].size()) {
    throw OptionError("the hierarchy of " + std::to_string(segments.size()) + " keyframes has no node " +
                      std::to_string(node) + " at level " + std::to_string(level) + " (levels 1.." +
                      std::to_string(levels.size()) + ")");
  }
  const auto [first, last] = levels[level - 1][node];
  std::vector<std::vector<Eigen::Vector3d>> clouds;
  std::vector<Rigid3d> initial;  // members' world poses before this node's BA
  if (level == 1) {
    const std::vector<Rigid3d> chain = ChainedChunkWorlds(in, segments[last - 1].chunk + 1);
    Progress progress("hierarchy: keyframes of level 1 node " + std::to_string(node), last - first);
    std::vector<TimedPose> poses;
    for (size_t m = first; m < last; ++m) {
      const Segment& segment = segments[m];
      if (m == first || segment.chunk != segments[m - 1].chunk) poses = ChunkLidarPoses(in, segment.chunk);
      clouds.push_back(KeyframeCloud(in, segment, poses));
      initial.push_back(chain[segment.chunk] * poses[segment.first].world_from_sensor);
      progress.Tick();
    }
  } else {
    const auto& below = levels[level - 2];
    for (size_t m = first; m < last; ++m) {
      const size_t members = below[m].second - below[m].first;
      // A node's frame is its first member's, whose pose its BA held.
      initial.push_back(ReadNodePoses(in, level - 1, m, members).front());
      clouds.push_back(ReadCloud(NodePath(in, level - 1, m, "bin")));
    }
  }
  std::vector<Rigid3d> adjusted = initial;
  if (clouds.size() > 1) {
    const LidarBAResult ba = RunLidarBA(clouds, initial, in.lidar.ba);
    adjusted = ba.world_from_scan;
    // The node's log (its job's standard output): what a user looks at when a seam is off.
    std::printf("hierarchy level %zu node %zu: %zu keyframes, %zu plane voxels, thickness %.4f -> %.4f m, %s\n", level,
                node, clouds.size(), ba.plane_voxels, ba.initial_thickness, ba.final_thickness,
                ba.optimised ? "adjusted" : "held at the chain (a guard)");
    for (const std::string& w : ba.warnings) std::printf("hierarchy level %zu node %zu: %s\n", level, node, w.c_str());
  }

  fs::create_directories(in.dir);
  const Rigid3d node_from_world = adjusted.front().Inverse();
  std::vector<Eigen::Vector3d> cloud;
  for (size_t i = 0; i < clouds.size(); ++i) {
    const Rigid3d node_from_member = node_from_world * adjusted[i];
    for (const Eigen::Vector3d& x : clouds[i]) cloud.push_back(node_from_member * x);
  }
  WriteCloud(NodePath(in, level, node, "bin"), DownsampleVoxelGrid(cloud, in.hierarchy.keyframe_cell));
  std::vector<TimedPose> poses;
  for (size_t i = 0; i < adjusted.size(); ++i) poses.push_back({static_cast<double>(i), adjusted[i]});
  WriteTumFile(NodePath(in, level, node, "poses"), poses);
  AtomicFile done(NodePath(in, level, node, "done"), false);
  done.stream() << HierarchyNodeKey(in, level, node) << "\n";
  done.Commit();
}

std::vector<ChunkPlacement> ChunkPlacements(const HierarchyInputs& in) {
  const size_t chunks = in.plan->chunks.size();
  const std::vector<Segment> segments = Segments(in);
  const HierarchyLevels levels = PlanHierarchy(segments.size(), in.hierarchy);
  // From the top down: the world pose of every node of the level below, then of the keyframes.
  std::vector<Rigid3d> world_of_node(segments.size());  // a single keyframe: its own pose, unmoved
  if (levels.empty()) {
    world_of_node[0] = ChunkLidarPoses(in, 0).front().world_from_sensor;
  }
  for (size_t level = levels.size(); level >= 1; --level) {
    const auto& nodes = levels[level - 1];
    std::vector<Rigid3d> world_of_member(nodes.back().second);
    for (size_t i = 0; i < nodes.size(); ++i) {
      const std::vector<Rigid3d> adjusted = ReadNodePoses(in, level, i, nodes[i].second - nodes[i].first);
      // The node's frame is its first member's; its correction moves the whole window (the top's
      // is the identity: it holds the gauge).
      const Rigid3d correction = level == levels.size() ? Rigid3d() : world_of_node[i] * adjusted.front().Inverse();
      for (size_t m = nodes[i].first; m < nodes[i].second; ++m) {
        world_of_member[m] = correction * adjusted[m - nodes[i].first];
      }
    }
    world_of_node = std::move(world_of_member);
  }
  // A keyframe's pose is its first LiDAR frame's: its correction takes the chunk's world there.
  std::vector<ChunkPlacement> placements(chunks);
  for (auto& p : placements) p.start_times.clear(), p.merged_from_chunk.clear();
  std::vector<TimedPose> poses;
  for (size_t m = 0; m < segments.size(); ++m) {
    const Segment& segment = segments[m];
    if (m == 0 || segment.chunk != segments[m - 1].chunk) poses = ChunkLidarPoses(in, segment.chunk);
    const TimedPose& first = poses[segment.first];
    placements[segment.chunk].start_times.push_back(first.timestamp);
    placements[segment.chunk].merged_from_chunk.push_back(world_of_node[m] * first.world_from_sensor.Inverse());
  }
  return placements;
}

}  // namespace lvba
