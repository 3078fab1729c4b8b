#pragma once
// `lvba eval`: colourise a radiance map from the poses being judged, render it into every evaluated
// image, compare with the real images (PSNR, SSIM, coverage), and, with ground truth, report pose
// and exposure errors. Poses come from the dataset or from a COLMAP model (matched by image name);
// exposures from the model's exposures.txt, an exposures file, or 1.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "evaluation/map_renderer.h"
#include "evaluation/pose_metrics.h"
#include "evaluation/radiance_map.h"
#include "scene/reconstruction.h"

namespace lvba {

struct EvaluationInput {
  const Dataset* dataset = nullptr;
  std::vector<Camera> cameras;            // intrinsics to render with, per rig camera
  std::vector<Rigid3d> world_from_cam;    // per dataset camera frame
  std::vector<double> exposures;          // per dataset camera frame
  std::vector<bool> evaluated;            // camera frames to evaluate (and colour the map)
  std::vector<Rigid3d> world_from_lidar;  // per dataset LiDAR frame
};

// The dataset's own poses, exposure 1, every camera frame evaluated.
EvaluationInput InputFromDataset(const Dataset& dataset);
// Poses (and exposures, and intrinsics) from a model; only the dataset images it contains are
// evaluated. Throws FormatError when no name matches or the model camera's size differs.
void ApplyModel(const Reconstruction& model, const std::string& model_dir, EvaluationInput* input);
// "name eps" entries; every evaluated image needs one. Throws FormatError naming the file and image.
void ApplyExposures(const std::map<std::string, double>& exposures, const std::string& path, EvaluationInput* input);
// LiDAR poses from a TUM file, matched to LiDAR frames by timestamp (within 1 ms).
void ApplyLidarPoses(const std::string& tum_path, EvaluationInput* input);
// Camera poses (world_from_cam) from a TUM file with camera-clock timestamps, matched within 1 ms.
void ApplyCameraPoses(const std::string& tum_path, EvaluationInput* input);

struct EvaluationOptions {
  RadianceMapOptions map;
  RenderOptions render;
  // When set, per-image "rendered | raw | |error| x4" PNGs, psnr_per_frame.svg and map_rgb.ply go here.
  std::string dump_dir;
  size_t dump_stride = 1;  // comparison PNGs of every k-th evaluated image only
  bool dump_map = true;    // also map_rgb.ply (and the PSNR plot) into dump_dir
  // Held-out colouring: the evaluated shots split by rank into even and odd ones, each half
  // rendered from a map coloured by the other half only. The paper's protocol colours the map
  // from the very images it is compared with, so poses that fit each image's own noise score
  // higher (measured: the map alignment started at the simulator's true poses drifts off them
  // and scores above them, docs/method.md); with held-out colouring an image's score depends on
  // how well its pose agrees with its neighbours', not with itself. No map_rgb.ply is dumped.
  bool held_out = false;
  // A recording of more evaluated shots than this is evaluated a window of this many shots at a
  // time, each with a map of its own (0: one map): the map of a window is what is held, so the
  // evaluation's memory stops growing with the drive (a 1,000-frame street's map took 1.2 GB).
  // Recordings up to it are evaluated as one, bit for bit as before.
  int window_shots = 500;
  // Only every n-th shot is evaluated (and colours the maps): a sample of a long drive
  // (applied by the run's evaluation, pipeline/run_steps.h; `lvba eval` evaluates what it is given).
  int every_nth_shot = 1;
  std::string Check() const;
};

struct ImageEvaluation {
  std::string name;
  double psnr = 0, ssim = 0, coverage = 0;
  uint32_t camera = 0;  // rig camera index
};

// The means over one rig camera's images (a rig of several cameras).
struct CameraEvaluation {
  std::string name;
  double psnr = 0, ssim = 0, coverage = 0;
  size_t images = 0;
};

struct EvaluationResult {
  std::vector<ImageEvaluation> images;
  double psnr = 0, ssim = 0, coverage = 0;  // means over images with any coverage
  std::vector<CameraEvaluation> cameras;    // per rig camera, when the rig has several
  size_t map_points = 0;
  std::optional<PoseErrors> pose_errors;
  std::optional<ErrorStats> exposure_errors;
  double colourise_seconds = 0, render_seconds = 0;
  // The protocol the figures were measured with (report.json's "protocol").
  RadianceMapOptions map_options;
  RenderOptions render_options;
  bool held_out = false;                    // EvaluationOptions::held_out
  int window_shots = 0;                      // shots per map when evaluated in windows (0: one map)
  // The colourised map that was rendered: a run writes it as map_rgb.ply instead of colourising
  // the same poses again. Null with held-out colouring (two maps, neither of every image) and
  // when evaluated in windows.
  std::shared_ptr<const RadianceMap> map;
};

EvaluationResult Evaluate(const EvaluationInput& input, const EvaluationOptions& options);

// Held-out colouring's halves: per camera frame 0 or 1 by the rank of its shot among the
// evaluated ones (a rig's images of one shot share a half), -1 where not evaluated. Throws
// OptionError with fewer than two evaluated shots.
std::vector<int> HeldOutHalves(const Dataset& dataset, const std::vector<bool>& evaluated);

// report.json: {"summary": {psnr, ssim, coverage, n_images, cameras: [{name, psnr, ssim, coverage,
// n_images}] for a rig of several cameras}, "protocol": {render, colouring ("all" or "held_out"), voxel_size_m,
// min_depth_m, min_range_m, max_range_m (null: no limit), max_splat_px (splat only)}, "images": [...], "map": {...},
// "pose_errors": {...}, "exposure_errors": {...}, "timings": {...}}. Non-finite numbers are null.
void WriteEvaluationReport(const std::string& path, const EvaluationResult& result);
// The same object as JSON text (run reports embed it).
std::string EvaluationReportJson(const EvaluationResult& result);
// The "protocol" object alone, as JSON text (run reports state it beside their metrics).
std::string EvaluationProtocolJson(const EvaluationResult& result);

}  // namespace lvba
