// judge_oracle_probe DATASET FRAMES MODEL_DIR EXPOSURES LIDAR_POSES [OUT_TUM] [key=value ...]
//
// How much can per-frame camera poses gain under `lvba eval` at all? A ceiling for the visual
// BA's pose part (issue 16): with the exposures and LiDAR poses held, each camera's pose is moved
// by a derivative-free pattern search to maximise that image's own held-out PSNR (the evaluation's
// render of the map coloured by the other half of the shots at their given poses). What no
// per-frame search finds, no pose refinement judged this way can deliver. Keys:
//   step_cm=2 step_deg=0.05 min_step_cm=0.25 rounds=2 common=0|1 render=points|splat
// common=1 first searches one offset shared by every camera (in each camera's own frame: the
// direction a per-frame search against a fixed map cannot see), scored by the mean held-out PSNR.
// A round searches every frame against the other half's map; the next round recolours the maps
// from the searched poses. Prints the held-out and the paper protocol's PSNR at the given and at
// the searched poses, and how far the search moved the cameras; OUT_TUM gets the searched
// camera poses (TUM, camera-clock times, one camera only).

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "colmap_io/model_io.h"
#include "dataset/dataset_loader.h"
#include "dataset/frame_cache.h"
#include "evaluation/evaluator.h"
#include "evaluation/image_metrics.h"
#include "util/parallel_for.h"

namespace lvba {
namespace {

struct SearchOptions {
  double step_m = 0.02, step_deg = 0.05, min_step_m = 0.0025;
  int rounds = 2;
  bool common = false;
  RenderOptions render;  // the judge's, `lvba eval --render`
};

double FramePsnr(const Dataset& d, const EvaluationInput& in, size_t i, const RadianceMap& map, const Rigid3d& world_from_cam,
                 const ImageRgb8& raw, const RenderOptions& render) {
  const RenderedImage r = RenderRadianceMap(map, in.cameras.at(d.camera_frames[i].camera), world_from_cam.Inverse(),
                                            in.exposures[i], render);
  return MaskedPsnr(r.image, raw, r.valid);
}

// Pattern search for the offset (in the camera frame, right-multiplied) that maximises `score`,
// from identity, over the six axes; the steps halve when no axis improves. Returns the offset
// and sets *best_score.
template <typename Score>
Rigid3d PatternSearch(const SearchOptions& s, const Score& score, double* best_score) {
  Rigid3d best;
  *best_score = score(best);
  double step_m = s.step_m, step_rad = s.step_deg * M_PI / 180;
  while (step_m >= s.min_step_m) {
    bool improved = false;
    for (int axis = 0; axis < 6; ++axis) {
      for (double sign : {1.0, -1.0}) {
        Eigen::Vector3d t = Eigen::Vector3d::Zero(), phi = Eigen::Vector3d::Zero();
        if (axis < 3) t[axis] = sign * step_m;
        else phi[axis - 3] = sign * step_rad;
        const Rigid3d trial = best * Rigid3d(ExpSO3(phi), t);
        const double p = score(trial);
        if (p > *best_score) *best_score = p, best = trial, improved = true;
      }
    }
    if (!improved) step_m /= 2, step_rad /= 2;
  }
  return best;
}

// One camera against a fixed map.
Rigid3d SearchPose(const Dataset& d, const EvaluationInput& in, size_t i, const RadianceMap& map, const SearchOptions& s) {
  const std::shared_ptr<const ImageRgb8> raw = ReadCameraImage(d, i);
  double psnr = 0;
  const Rigid3d offset = PatternSearch(
      s, [&](const Rigid3d& o) { return FramePsnr(d, in, i, map, in.world_from_cam[i] * o, *raw, s.render); }, &psnr);
  return in.world_from_cam[i] * offset;
}

double Score(const EvaluationInput& in, bool held_out, const SearchOptions& s) {
  EvaluationOptions options;
  options.held_out = held_out;
  options.render = s.render;
  return Evaluate(in, options).psnr;
}

// One offset applied to every camera, each trial a whole held-out `lvba eval` (the maps
// recoloured every time).
void SearchCommonOffset(const SearchOptions& s, EvaluationInput* in) {
  const std::vector<Rigid3d> start = in->world_from_cam;
  auto apply = [&](const Rigid3d& offset) {
    for (size_t i = 0; i < start.size(); ++i) in->world_from_cam[i] = start[i] * offset;
  };
  double best_psnr = 0;
  const Rigid3d best_offset = PatternSearch(
      s,
      [&](const Rigid3d& o) {
        apply(o);
        return Score(*in, true, s);
      },
      &best_psnr);
  apply(best_offset);
  const Eigen::AngleAxisd turn(best_offset.rotation);
  const Eigen::Vector3d turn_deg = turn.axis() * turn.angle() * 180 / M_PI;
  std::printf("common offset (camera axes): %.2f %.2f %.2f cm, %.3f %.3f %.3f deg; held out %.3f dB, paper protocol %.3f dB\n",
              100 * best_offset.translation.x(), 100 * best_offset.translation.y(), 100 * best_offset.translation.z(),
              turn_deg.x(), turn_deg.y(), turn_deg.z(), best_psnr, Score(*in, false, s));
  std::fflush(stdout);
}

int Main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr, "usage: judge_oracle_probe DATASET FRAMES MODEL_DIR EXPOSURES LIDAR_POSES [OUT_TUM] [key=value ...]\n");
    return 2;
  }
  DatasetLoadOptions load;
  load.select_keyframes = false;
  ParseFrameRange(argv[2], &load);
  const Dataset d = LoadDataset(argv[1], load);
  EvaluationInput in = InputFromDataset(d);
  ApplyModel(ReadModel(argv[3]), argv[3], &in);
  ApplyExposures(ReadExposuresFile(argv[4]), argv[4], &in);
  ApplyLidarPoses(argv[5], &in);
  std::string out_tum;
  SearchOptions s;
  for (int a = 6; a < argc; ++a) {
    const std::string arg = argv[a];
    const size_t eq = arg.find('=');
    if (eq == std::string::npos) {
      out_tum = arg;
      continue;
    }
    const std::string key = arg.substr(0, eq);
    if (key == "render") {
      if (!RenderModeFromName(arg.substr(eq + 1), &s.render.mode)) {
        std::fprintf(stderr, "render must be points or splat\n");
        return 2;
      }
      continue;
    }
    const double value = std::stod(arg.substr(eq + 1));
    if (key == "step_cm") s.step_m = value / 100;
    else if (key == "step_deg") s.step_deg = value;
    else if (key == "min_step_cm") s.min_step_m = value / 100;
    else if (key == "rounds") s.rounds = static_cast<int>(value);
    else if (key == "common") s.common = value != 0;
    else {
      std::fprintf(stderr, "unknown key %s\n", key.c_str());
      return 2;
    }
  }
  const std::vector<Rigid3d> given = in.world_from_cam;
  std::printf("given poses: held out %.3f dB, paper protocol %.3f dB\n", Score(in, true, s), Score(in, false, s));
  if (s.common) SearchCommonOffset(s, &in);
  const EvaluationOptions defaults;
  std::vector<size_t> frames;
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    if (in.evaluated[i]) frames.push_back(i);
  }
  const std::vector<int> half = HeldOutHalves(d, in.evaluated);
  for (int round = 0; round < s.rounds; ++round) {
    // maps[h] renders half h, coloured by the other half, as --held-out does.
    std::vector<RadianceMap> maps;
    for (int h : {0, 1}) {
      std::vector<bool> colours(d.camera_frames.size());
      for (size_t i : frames) colours[i] = half[i] == 1 - h;
      maps.push_back(BuildRadianceMap(d, in.world_from_lidar, in.world_from_cam, in.exposures, colours, defaults.map));
    }
    std::vector<Rigid3d> searched = in.world_from_cam;
    ParallelFor(static_cast<long>(frames.size()), [&](long k) {
      searched[frames[k]] = SearchPose(d, in, frames[k], maps[half[frames[k]]], s);
    });
    in.world_from_cam = searched;
    std::vector<double> moved_cm, turned_deg;
    for (size_t i : frames) {
      moved_cm.push_back(100 * TranslationDifference(in.world_from_cam[i], given[i]));
      turned_deg.push_back(RotationDifferenceDeg(in.world_from_cam[i].rotation, given[i].rotation));
    }
    std::sort(moved_cm.begin(), moved_cm.end());
    std::sort(turned_deg.begin(), turned_deg.end());
    std::printf("round %d: held out %.3f dB, paper protocol %.3f dB; moved median %.2f cm (max %.2f), turned median %.3f deg (max %.3f)\n",
                round + 1, Score(in, true, s), Score(in, false, s), moved_cm[moved_cm.size() / 2], moved_cm.back(),
                turned_deg[turned_deg.size() / 2], turned_deg.back());
    std::fflush(stdout);
  }
  if (!out_tum.empty()) {
    std::ofstream f(out_tum);
    f.precision(9);
    for (size_t i : frames) {
      const Rigid3d& p = in.world_from_cam[i];
      f << std::fixed << d.camera_frames[i].timestamp + d.rig.cameras[d.camera_frames[i].camera].time_offset << " "
        << p.translation.x() << " " << p.translation.y() << " " << p.translation.z() << " " << p.rotation.x() << " "
        << p.rotation.y() << " " << p.rotation.z() << " " << p.rotation.w() << "\n";
    }
  }
  return 0;
}

}  // namespace
}  // namespace lvba

int main(int argc, char** argv) { return lvba::Main(argc, argv); }
