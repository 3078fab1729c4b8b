#include "evaluation/evaluator.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>

#include "dataset/frame_cache.h"
#include "evaluation/eval_dump.h"
#include "evaluation/image_metrics.h"
#include "evaluation/shot_windows.h"
#include "geometry/timed_pose.h"
#include "image/image_io.h"
#include "image/undistort.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/progress.h"
#include "util/parallel_for.h"

namespace lvba {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json StatsJson(const ErrorStats& s) {
  return {{"median", Number(s.median)}, {"mean", Number(s.mean)}, {"max", Number(s.max)}};
}

nlohmann::json SummaryObject(const EvaluationResult& r) {
  nlohmann::json j = {{"psnr", Number(r.psnr)}, {"ssim", Number(r.ssim)}, {"coverage", Number(r.coverage)},
                      {"n_images", r.images.size()}};
  if (!r.cameras.empty()) {
    j["cameras"] = nlohmann::json::array();
    for (const CameraEvaluation& c : r.cameras) {
      j["cameras"].push_back({{"name", c.name}, {"psnr", Number(c.psnr)}, {"ssim", Number(c.ssim)},
                              {"coverage", Number(c.coverage)}, {"n_images", c.images}});
    }
  }
  return j;
}

// Means over the images with any coverage; `camera` < 0 takes every image.
void MeanOf(const std::vector<ImageEvaluation>& images, int camera, double* psnr, double* ssim, double* coverage) {
  size_t counted = 0;
  *psnr = *ssim = *coverage = 0;
  for (const ImageEvaluation& e : images) {
    if ((camera >= 0 && e.camera != uint32_t(camera)) || !(e.coverage > 0) || !std::isfinite(e.psnr)) continue;
    *psnr += e.psnr, *ssim += e.ssim, *coverage += e.coverage;
    ++counted;
  }
  if (counted > 0) *psnr /= counted, *ssim /= counted, *coverage /= counted;
}

nlohmann::json ProtocolObject(const EvaluationResult& r) {
  nlohmann::json j = {{"render", RenderModeName(r.render_options.mode)},
                      {"colouring", r.held_out ? "held_out" : "all"},
                      {"voxel_size_m", r.map_options.voxel_size},
                      {"min_depth_m", r.map_options.min_depth},
                      {"min_range_m", r.map_options.min_range},
                      {"max_range_m", r.map_options.max_range > 0 ? nlohmann::json(r.map_options.max_range) : nullptr},
                      // Shots per map (0: one map of every evaluated image).
                      {"window_shots", r.window_shots}};
  if (r.render_options.mode == RenderMode::kSplat) j["max_splat_px"] = r.render_options.max_splat_half_size;
  return j;
}

}  // namespace

std::string EvaluationOptions::Check() const {
  for (const std::string& problem : {map.Check(), render.Check()}) {
    if (!problem.empty()) return problem;
  }
  if (std::abs(map.voxel_size - render.voxel_size) > 1e-12) return "map and render voxel sizes must agree";
  if (every_nth_shot < 1) return "evaluation.every_nth_shot must be at least 1";
  if (window_shots < 0) return "evaluation.window_shots must be >= 0";
  return "";
}

EvaluationInput InputFromDataset(const Dataset& dataset) {
  EvaluationInput input;
  input.dataset = &dataset;
  for (const RigCamera& c : dataset.rig.cameras) input.cameras.push_back(c.camera);
  for (const CameraFrame& f : dataset.camera_frames) input.world_from_cam.push_back(f.world_from_cam);
  input.exposures.assign(dataset.camera_frames.size(), 1.0);
  input.evaluated.assign(dataset.camera_frames.size(), true);
  for (const LidarFrame& f : dataset.lidar_frames) input.world_from_lidar.push_back(f.world_from_lidar);
  return input;
}

void ApplyModel(const Reconstruction& model, const std::string& model_dir, EvaluationInput* input) {
  const Dataset& d = *input->dataset;
  size_t matched = 0;
  std::vector<const Camera*> model_camera(d.rig.cameras.size(), nullptr);  // per rig camera
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    const Image* image = model.FindImageWithName(d.camera_frames[i].name);
    input->evaluated[i] = image != nullptr;
    if (image == nullptr) continue;
    input->world_from_cam[i] = image->cam_from_world.Inverse();
    input->exposures[i] = image->exposure;
    const Camera* camera = &model.GetCamera(image->camera_id);
    const Camera*& seen = model_camera[d.camera_frames[i].camera];
    if (seen != nullptr && seen != camera) {
      throw FormatError(model_dir + ": image " + image->name + " has camera " + std::to_string(camera->camera_id) +
                        " but other images of its rig camera have camera " + std::to_string(seen->camera_id));
    }
    seen = camera;
    ++matched;
  }
  if (matched == 0) {
    throw FormatError(model_dir + ": none of the model's " + std::to_string(model.Images().size()) +
                      " image names matches an image of the dataset (e.g. '" +
                      (model.Images().empty() ? std::string("") : model.Images().begin()->second.name) + "' vs '" +
                      d.camera_frames.front().name + "')");
  }
  for (size_t k = 0; k < d.rig.cameras.size(); ++k) {
    const Camera* camera = model_camera[k];
    if (camera == nullptr) continue;
    const Camera& own = d.rig.cameras[k].camera;
    if (camera->width != own.width || camera->height != own.height) {
      throw FormatError(model_dir + ": image size mismatch: the model's camera " + std::to_string(camera->camera_id) +
                        " is " + std::to_string(camera->width) + "x" + std::to_string(camera->height) +
                        " but the dataset's images are " + std::to_string(own.width) + "x" + std::to_string(own.height));
    }
    // lvba's own model of a distorted rig describes the undistorted copies in OUT/images
    // (pipeline/trainer_outputs.h); the dataset's images are the distorted originals.
    const Camera undistorted = PinholeOf(own);
    const bool own_undistorted =
        !IsPinhole(own) && camera->model_id == undistorted.model_id && camera->params == undistorted.params;
    input->cameras[k] = own_undistorted ? own : *camera;
  }
}

void ApplyExposures(const std::map<std::string, double>& exposures, const std::string& path, EvaluationInput* input) {
  const Dataset& d = *input->dataset;
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    if (!input->evaluated[i]) continue;
    auto it = exposures.find(d.camera_frames[i].name);
    if (it == exposures.end()) throw FormatError(path + ": no exposure for image " + d.camera_frames[i].name);
    input->exposures[i] = it->second;
  }
}

namespace {

// For each time, the pose of `tum_path` within 1 ms of it; throws FormatError naming the first miss.

}  // namespace

void ApplyLidarPoses(const std::string& tum_path, EvaluationInput* input) {
  std::vector<double> times;
  for (const LidarFrame& f : input->dataset->lidar_frames) times.push_back(f.timestamp);
  input->world_from_lidar = PosesAtTimes(tum_path, times, "LiDAR frame");
}

void ApplyCameraPoses(const std::string& tum_path, EvaluationInput* input) {
  std::vector<double> times;
  const Dataset& d = *input->dataset;
  if (d.rig.cameras.size() > 1) {
    throw OptionError(tum_path + ": TUM camera poses are matched by time, which cannot tell a rig's cameras apart; "
                      "evaluate a COLMAP model (--model) instead");
  }
  for (const CameraFrame& f : d.camera_frames) times.push_back(f.timestamp + d.rig.cameras[0].time_offset);
  input->world_from_cam = PosesAtTimes(tum_path, times, "camera frame");
}

namespace {

// Colourise and render: the per-image figures, the map and the timings, no summary.
EvaluationResult EvaluateImages(const EvaluationInput& input, const EvaluationOptions& options) {
  const Dataset& d = *input.dataset;
  EvaluationResult result;  // the protocol fields are Evaluate's
  std::vector<size_t> frames;
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    if (input.evaluated[i]) frames.push_back(i);
  }
  // Which map renders each evaluated image: the one map, or with held-out colouring the map of
  // the other half of the shots.
  std::vector<int> half_of(d.camera_frames.size(), 0);
  auto start = std::chrono::steady_clock::now();
  std::vector<std::shared_ptr<const RadianceMap>> maps;
  if (options.held_out) {
    half_of = HeldOutHalves(d, input.evaluated);
    // maps[h] renders half h, so it is coloured by the other half.
    for (int h : {0, 1}) {
      std::vector<bool> colours(d.camera_frames.size());
      for (size_t i : frames) colours[i] = half_of[i] == 1 - h;
      maps.push_back(std::make_shared<const RadianceMap>(BuildRadianceMap(
          d, input.world_from_lidar, input.world_from_cam, input.exposures, colours, options.map)));
    }
    result.map_points = std::max(maps[0]->Size(), maps[1]->Size());
  } else {
    result.map = std::make_shared<const RadianceMap>(
        BuildRadianceMap(d, input.world_from_lidar, input.world_from_cam, input.exposures, input.evaluated, options.map));
    maps.push_back(result.map);
    result.map_points = result.map->Size();
  }
  result.colourise_seconds = Seconds(start);

  start = std::chrono::steady_clock::now();
  result.images.resize(frames.size());
  if (!options.dump_dir.empty()) std::filesystem::create_directories(options.dump_dir);
  Progress progress("eval: render and compare", frames.size());
  ParallelFor(static_cast<long>(frames.size()), [&](long k) {
    const size_t i = frames[k];
    const std::shared_ptr<const ImageRgb8> raw_image = ReadCameraImage(d, i);
    const ImageRgb8& raw = *raw_image;
    const RenderedImage rendered =
        RenderRadianceMap(*maps[half_of[i]], input.cameras.at(d.camera_frames[i].camera), input.world_from_cam[i].Inverse(),
                          input.exposures[i], options.render);
    ImageEvaluation& e = result.images[k];
    e.name = d.camera_frames[i].name;
    e.camera = d.camera_frames[i].camera;
    e.coverage = rendered.Coverage();
    e.psnr = MaskedPsnr(rendered.image, raw, rendered.valid);
    e.ssim = MaskedSsim(rendered.image, raw, rendered.valid);
    if (!options.dump_dir.empty() && k % std::max<size_t>(options.dump_stride, 1) == 0) {
      WriteComparisonPng(options.dump_dir, e.name, rendered, raw);
    }
    progress.Tick();
  });
  result.render_seconds = Seconds(start);
  return result;
}

// EvaluateImages a window of `window_shots` evaluated shots at a time (evaluation/shot_windows.h):
// each window's map is coloured by its own images and their scans, so the map held is one
// window's, whatever the recording's length. The figures are per image as before; an image near a
// window's edge is rendered from a map its neighbours beyond the edge did not colour.
EvaluationResult EvaluateImagesInWindows(const EvaluationInput& input, const EvaluationOptions& options) {
  EvaluationResult result;
  ForEachShotWindow(input, options.window_shots, [&](const EvaluationInput& window) {
    EvaluationResult part = EvaluateImages(window, options);
    result.images.insert(result.images.end(), part.images.begin(), part.images.end());
    result.map_points = std::max(result.map_points, part.map_points);
    result.colourise_seconds += part.colourise_seconds;
    result.render_seconds += part.render_seconds;
  });
  return result;
}

}  // namespace

EvaluationResult Evaluate(const EvaluationInput& input, const EvaluationOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw OptionError(problem);
  const Dataset& d = *input.dataset;
  std::vector<size_t> frames;
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    if (input.evaluated[i]) frames.push_back(i);
  }
  const bool windowed = NeedsShotWindows(input, options.window_shots);
  EvaluationResult result = windowed ? EvaluateImagesInWindows(input, options) : EvaluateImages(input, options);
  result.map_options = options.map;
  result.render_options = options.render;
  result.held_out = options.held_out;
  result.window_shots = windowed ? options.window_shots : 0;
  MeanOf(result.images, -1, &result.psnr, &result.ssim, &result.coverage);
  if (d.rig.cameras.size() > 1) {
    for (size_t c = 0; c < d.rig.cameras.size(); ++c) {
      CameraEvaluation camera;
      camera.name = d.rig.cameras[c].name;
      for (const ImageEvaluation& e : result.images) camera.images += e.camera == c ? 1 : 0;
      MeanOf(result.images, static_cast<int>(c), &camera.psnr, &camera.ssim, &camera.coverage);
      result.cameras.push_back(camera);
    }
  }

  if (d.ground_truth && d.ground_truth->world_from_cam.size() == d.camera_frames.size()) {
    std::vector<Rigid3d> est, gt;
    for (size_t i : frames) est.push_back(input.world_from_cam[i]), gt.push_back(d.ground_truth->world_from_cam[i]);
    result.pose_errors = ComputePoseErrors(est, gt);
  }
  if (d.ground_truth && !d.ground_truth->exposures.empty()) {
    std::vector<double> est, gt;
    for (size_t i : frames) {
      auto it = d.ground_truth->exposures.find(d.camera_frames[i].name);
      if (it == d.ground_truth->exposures.end()) continue;
      est.push_back(input.exposures[i]), gt.push_back(it->second);
    }
    if (!est.empty()) result.exposure_errors = ComputeExposureErrors(est, gt);
  }
  if (!options.dump_dir.empty() && options.dump_map) {
    WritePsnrPlotSvg(options.dump_dir + "/psnr_per_frame.svg", result.images);
    if (result.map) WriteRadianceMapPly(options.dump_dir + "/map_rgb.ply", *result.map);
  }
  return result;
}

std::vector<int> HeldOutHalves(const Dataset& dataset, const std::vector<bool>& evaluated) {
  std::map<uint32_t, size_t> shot_rank;
  for (size_t i = 0; i < dataset.camera_frames.size(); ++i) {
    if (evaluated[i]) shot_rank.emplace(dataset.camera_frames[i].shot, 0);
  }
  if (shot_rank.size() < 2) throw OptionError("held-out colouring needs at least two evaluated shots");
  size_t rank = 0;
  for (auto& [shot, r] : shot_rank) r = rank++;
  std::vector<int> half(dataset.camera_frames.size(), -1);
  for (size_t i = 0; i < dataset.camera_frames.size(); ++i) {
    if (evaluated[i]) half[i] = static_cast<int>(shot_rank.at(dataset.camera_frames[i].shot) % 2);
  }
  return half;
}

std::string EvaluationProtocolJson(const EvaluationResult& result) { return ProtocolObject(result).dump(); }

std::string EvaluationReportJson(const EvaluationResult& r) {
  nlohmann::json j;
  j["summary"] = SummaryObject(r);
  j["protocol"] = ProtocolObject(r);
  nlohmann::json images = nlohmann::json::array();
  for (const ImageEvaluation& e : r.images) {
    images.push_back({{"name", e.name}, {"psnr", Number(e.psnr)}, {"ssim", Number(e.ssim)}, {"coverage", Number(e.coverage)}});
  }
  j["images"] = images;
  j["map"] = {{"points", r.map_points}};
  if (r.pose_errors) {
    const PoseErrors& p = *r.pose_errors;
    j["pose_errors"] = {{"translation_m", {{"raw", StatsJson(p.translation_raw)}, {"aligned", StatsJson(p.translation_aligned)}}},
                        {"rotation_deg", {{"raw", StatsJson(p.rotation_raw_deg)}, {"aligned", StatsJson(p.rotation_aligned_deg)}}}};
  }
  if (r.exposure_errors) j["exposure_errors"] = StatsJson(*r.exposure_errors);
  j["timings"] = {{"colourise_s", r.colourise_seconds}, {"render_s", r.render_seconds}};
  return j.dump();
}

void WriteEvaluationReport(const std::string& path, const EvaluationResult& r) {
  AtomicFile file(path, false);
  file.stream() << nlohmann::json::parse(EvaluationReportJson(r)).dump(2) << "\n";
  file.Commit();
}

}  // namespace lvba
