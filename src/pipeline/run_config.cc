#include "pipeline/run_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <iomanip>
#include <limits>
#include <sstream>

#include "util/error.h"
#include "util/nearest_name.h"
#include "util/readable_file.h"

namespace lvba {

std::vector<ConfigKey> ConfigKeys(RunOptions* o) {
  LidarStageOptions& l = o->lidar;
  VisualBAOptions& v = o->visual;
  EvaluationOptions& e = o->evaluation;
  return {
      {"input.frame_cache_mib", "decoded images and scans kept for the stages (MiB; 0: read each time)",
       &o->frame_cache_mib},
      // LiDAR BA (paper Sec. II-B) and its products.
      {"lidar.skip_ba", "keep the input LiDAR poses (--skip-lidar-ba)", &l.skip_ba},
      {"lidar.root_voxel_size", "root voxel size of the final outer iterations (m)", &l.ba.voxels.root_voxel_size},
      {"lidar.root_voxel_sizes", "root voxel size per outer iteration, coarse to fine (m)", &l.ba.root_voxel_sizes},
      {"lidar.max_layers", "octree splits below a root voxel", &l.ba.voxels.max_layers},
      {"lidar.min_points", "points per voxel node", &l.ba.voxels.min_points},
      {"lidar.plane_eigen_ratio", "plane test: lambda_min / lambda_mid below this", &l.ba.voxels.plane_eigen_ratio},
      {"lidar.plane_max_thickness", "plane test: sqrt(lambda_min) below this (m)", &l.ba.voxels.plane_max_thickness},
      {"lidar.min_scans", "scans per plane voxel", &l.ba.voxels.min_scans},
      {"lidar.downsample", "voxel-grid cell the scans are reduced to first (m)", &l.ba.downsample},
      {"lidar.max_range", "farther scan points are dropped (m)", &l.ba.max_range},
      {"lidar.min_range", "nearer scan points (the vehicle) are dropped (m)", &l.min_range},
      {"lidar.max_lm_iterations", "LM iterations per outer iteration", &l.ba.max_lm_iterations},
      {"lidar.step_tolerance", "LM stops when no scan would move more than this (rad, m)", &l.ba.step_tolerance},
      {"lidar.min_planes", "plane voxels needed in total, else the input poses are kept", &l.ba.min_planes},
      {"lidar.min_planes_per_scan", "a scan seeing fewer planes keeps its input pose", &l.ba.min_planes_per_scan},
      {"lidar.min_plane_point_fraction", "fewer plane points than this fraction of all points: unstructured scene, input poses kept",
       &l.ba.min_plane_point_fraction},
      {"lidar.dense_max_scans", "up to this many free scans the normal equations are dense, past it sparse",
       &l.ba.dense_max_scans},
      {"lidar.max_scan_move_m", "a scan the BA moves further from its input slid: input pose kept (m)",
       &l.ba.max_scan_move_m},
      {"lidar.max_scan_turn_deg", "the same, rotation (deg)", &l.ba.max_scan_turn_deg},
      {"lidar.degeneracy_ratio", "Hessian block eigenvalue ratio below which a scan is degenerate", &l.ba.degeneracy_ratio},
      {"lidar.plane_point_spacing", "spacing of the plane points handed to the visual BA (m)", &l.plane_point_spacing},
      {"lidar.visibility_voxel_size", "global visibility voxel map cell (m), Sec. II-C-3a", &l.visibility.voxel_size},
      {"lidar.visibility_time_window", "camera frames within this of a scan count as near it (s)", &l.visibility.time_window},
      // Visual BA (Sec. II-C, Appendix A).
      {"visual.pyramid_levels", "coarse-to-fine levels (II-C-5)", &v.pyramid_levels},
      {"visual.outer_iterations", "per level: regenerate scene points, visibility, reference colours", &v.outer_iterations},
      {"visual.max_lm_iterations", "LM iterations per outer iteration", &v.max_lm_iterations},
      {"visual.function_tolerance", "LM stops when a step lowers the cost by less than this fraction", &v.function_tolerance},
      {"visual.solver", "direct (normal equations per image pair) or ceres", &v.solver},
      {"visual.image_blur_sigma", "Gaussian blur of each pyramid level (pixels)", &v.image_blur_sigma},
      {"visual.patch_size", "N of the N x N patch (odd)", &v.patch_size},
      {"visual.grid_cell", "scene point grid cell (pixels of the level), II-C-1", &v.grid_cell},
      {"visual.min_dog_score", "DoG score (8-bit levels) below which a cell gives no point", &v.min_dog_score},
      {"visual.lidar_window", "plane points from LiDAR frames within +-this of the camera's nearest", &v.lidar_window},
      {"visual.support_radius", "a patch's outline needs same-plane LiDAR points this near (m)", &v.support_radius},
      {"visual.alpha0", "eq. (2): normal test of reference frames", &v.alpha0},
      {"visual.alpha1", "eq. (3): |d^T z_C| view direction vs optical axis", &v.alpha1},
      {"visual.alpha2", "eq. (3): |d^T n| view direction vs surface normal", &v.alpha2},
      {"visual.alpha3", "eq. (3): NCC of reference and warped target patch", &v.alpha3},
      {"visual.window", "local visibility: targets within +-this many frames", &v.window},
      {"visual.rig_window", "a rig's other cameras: targets within +-this many shots", &v.rig_window},
      {"visual.global_points", "global scene points, II-C-3 (--no-global-points)", &v.global_points},
      {"visual.estimate_exposure", "relative exposure times, Appendix A (--no-exposure)", &v.estimate_exposure},
      {"visual.measure_photometric_noise", "divide residuals by their measured spread x sqrt(redundancy)",
       &v.measure_photometric_noise},
      {"visual.photometric_sigma", "otherwise: image noise (8-bit levels) residuals are divided by", &v.photometric_sigma},
      {"visual.loss", "robust loss: huber, cauchy or none", &v.loss},
      {"visual.loss_scale", "robust loss scale (sigmas per residual)", &v.loss_scale},
      {"visual.outlier_factor", "patches with RMS above this times the median are dropped", &v.outlier_factor},
      {"visual.prior_rotation_deg", "pose prior sigma towards the LiDAR pose (deg)", &v.prior_rotation_deg},
      {"visual.prior_translation_m", "pose prior sigma towards the LiDAR pose (m)", &v.prior_translation_m},
      {"visual.estimate_extrinsic_correction", "estimate one rigid correction of lidar_from_cam shared by all priors",
       &v.estimate_extrinsic_correction},
      {"visual.rig_rigid", "a rig's cameras of one shot keep their calibrated relative poses (one pose per shot)",
       &v.rig_rigid},
      {"visual.rig_prior_deg", "a rigid rig: prior sigma (deg) of each camera's calibration relative to the first's",
       &v.rig_prior_deg},
      {"visual.rig_prior_m", "a rigid rig: prior sigma (m) of each camera's calibration relative to the first's",
       &v.rig_prior_m},
      {"visual.rig_tie_deg", "a rigid rig: how far (deg) a shot's images may turn from their relative pose", &v.rig_tie_deg},
      {"visual.rig_tie_m", "a rigid rig: how far (m) a shot's images may move from their relative pose", &v.rig_tie_m},
      {"visual.extrinsic_prior_deg", "prior sigma of that correction (deg): the extrinsic's uncertainty", &v.extrinsic_prior_deg},
      {"visual.extrinsic_prior_m", "prior sigma of that correction (m): held unless raised (docs/method.md, Visual BA)",
       &v.extrinsic_prior_m},
      {"visual.extrinsic_min_chi2", "D is kept only above this chi-square from identity (3 dof; 0: always)",
       &v.extrinsic_min_chi2},
      {"visual.extrinsic_shrink", "above it, keep the fraction 1 - extrinsic_min_chi2 / chi2 of D (and of each E), not all",
       &v.extrinsic_shrink},
      {"visual.common_offset_prior_m", "per-frame deviations from the priors kept zero-mean to this sigma (m)",
       &v.common_offset_prior_m},
      {"visual.common_offset_window", "over each run of this many consecutive frames (0: all)", &v.common_offset_window},
      {"visual.max_pose_change_m", "a frame moving farther keeps its input pose (m)", &v.max_pose_change_m},
      {"visual.max_pose_change_deg", "a frame turning farther keeps its input pose (deg)", &v.max_pose_change_deg},
      {"visual.min_residuals_per_frame", "a frame with fewer observations keeps its input pose", &v.min_residuals_per_frame},
      {"visual.skip", "stop after the LiDAR stage", &o->skip_visual_ba},
      // Map alignment: each image against the map coloured by the others (after the visual BA).
      {"alignment.enabled", "align every image to the coloured LiDAR map after the visual BA (--no-map-alignment)",
       &o->alignment.enabled},
      {"alignment.voxel_size", "map voxel (m)", &o->alignment.voxel_size},
      {"alignment.blur_sigmas", "Gaussian blur per level, coarse to fine (pixels)", &o->alignment.blur_sigmas},
      {"alignment.rounds_per_level", "colour-then-align rounds per level", &o->alignment.rounds_per_level},
      {"alignment.max_iterations", "LM iterations per image and round", &o->alignment.max_iterations},
      {"alignment.huber", "Huber threshold on a voxel's RGB residual (8-bit levels)", &o->alignment.huber},
      {"alignment.prior_translation_m", "prior sigma towards the LiDAR's camera pose, camera axes (m)",
       &o->alignment.prior_translation_m},
      {"alignment.prior_rotation_deg", "prior sigma towards the LiDAR's camera rotation (deg)", &o->alignment.prior_rotation_deg},
      {"alignment.prior_start", "start from the priors when their map agrees with them better than the patch BA's with its",
       &o->alignment.prior_start},
      {"alignment.hold_mean_rotation", "the cameras' mean rotation from their priors is held at zero",
       &o->alignment.hold_mean_rotation},
      {"alignment.hold_mean_translation", "the cameras' mean offset from their priors is held at zero",
       &o->alignment.hold_mean_translation},
      {"alignment.hold_window", "over each image's window of this many images (0: all)", &o->alignment.hold_window},
      {"alignment.min_voxels", "an image seeing fewer map voxels keeps its pose", &o->alignment.min_voxels},
      {"alignment.max_translation", "an image moved farther is put back (m)", &o->alignment.max_translation},
      {"alignment.max_rotation_deg", "an image turned farther is put back (deg)", &o->alignment.max_rotation_deg},
      // Colorize-and-render evaluation (Sec. III-B).
      {"evaluation.enabled", "evaluate before and after each stage", &o->evaluate},
      {"evaluation.voxel_size", "radiance map voxel size (m)", &e.map.voxel_size},
      {"evaluation.min_depth", "points nearer their camera are skipped (m)", &e.map.min_depth},
      {"evaluation.render", "points (one pixel per map point) or splat (voxel-sized squares)", &e.render.mode},
      {"evaluation.min_range", "LiDAR points nearer the scanner are not coloured (m)", &e.map.min_range},
      {"evaluation.max_range", "nor farther ones (m; 0: no limit)", &e.map.max_range},
      {"evaluation.max_splat", "largest splat half-size (pixels), render: splat", &e.render.max_splat_half_size},
      {"evaluation.window_shots", "more evaluated shots than this: one map per window of this many (0: one map)",
       &e.window_shots},
      {"evaluation.every_nth_shot", "evaluate (and colour the maps with) every n-th shot only", &e.every_nth_shot},
      // Chunked runs and merges (docs/long_recordings.md).
      {"chunks.max_overlap_m", "a chunk disagreeing more with the one before in their overlap is bad: exit 3 (m)",
       &o->chunk_overlap.max_translation_m},
      {"chunks.max_overlap_deg", "the same, rotation (deg)", &o->chunk_overlap.max_rotation_deg},
      {"chunks.hierarchy", "one gauge: a hierarchical LiDAR BA over the chunks' keyframes (false: the overlap chain)",
       &o->hierarchy.enabled},
      {"chunks.hierarchy_window", "keyframes per node of a level below the top", &o->hierarchy.window},
      {"chunks.hierarchy_top", "a level of at most this many keyframes is solved as one top BA", &o->hierarchy.max_top},
      {"chunks.keyframe_cell", "voxel-grid cell of the keyframe clouds (m)", &o->hierarchy.keyframe_cell},
      {"chunks.keyframe_frames", "camera frames per bottom keyframe of the hierarchy (a piece of a chunk)",
       &o->hierarchy.keyframe_frames},
      {"output.write_pcd", "also write map_rgb.pcd", &o->write_pcd},
      {"output.images", "images/ for 3DGS / nerfstudio: links, or undistorted PINHOLE copies", &o->trainer.images},
      {"output.depths", "depths/<stem>.png: LiDAR depth per image, 16-bit millimetres, 0 = none", &o->trainer.depths},
      {"output.depth_window", "scans on each side of an image's nearest one that give its depth", &o->trainer.depth_window},
      {"output.transforms_json", "nerfstudio's transforms.json", &o->trainer.transforms_json},
      {"output.init_points", "points of sparse_pc.ply, the trainers' coloured initial cloud (0: none)", &o->trainer.init_points},
      {"output.normalize_exposure", "images/ divided by each image's exposure (trainers without appearance codes)",
       &o->trainer.normalize_exposure},
      {"output.colour_points3D", "points3D RGB: exposure-compensated mean over the track, in frame 0's exposure",
       &o->colour_points3D},
  };
}

namespace {

[[noreturn]] void Fail(const std::string& path, const YAML::Node& node, const std::string& message) {
  throw FormatError(WhereInFile(path, node.Mark().line >= 0 ? node.Mark().line + 1 : 0, message));
}

template <typename T>
T Scalar(const std::string& path, const std::string& key, const YAML::Node& node, const char* expected) {
  if (!node.IsScalar()) Fail(path, node, key + ": expected " + std::string(expected));
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    Fail(path, node, key + ": expected " + std::string(expected) + ", got '" + node.Scalar() + "'");
  }
}

struct Setter {
  const std::string& path;
  const std::string& key;
  const YAML::Node& node;
  void operator()(double* v) const { *v = Scalar<double>(path, key, node, "a number"); }
  void operator()(int* v) const { *v = Scalar<int>(path, key, node, "an integer"); }
  void operator()(bool* v) const { *v = Scalar<bool>(path, key, node, "true or false"); }
  void operator()(std::string* v) const { *v = Scalar<std::string>(path, key, node, "a string"); }
  void operator()(LossFunctionType* v) const {
    const std::string name = Scalar<std::string>(path, key, node, "huber, cauchy or none");
    if (!LossFunctionTypeFromName(name, v)) Fail(path, node, key + ": expected huber, cauchy or none, got '" + name + "'");
  }
  void operator()(VisualSolverType* v) const {
    const std::string name = Scalar<std::string>(path, key, node, "direct or ceres");
    if (!VisualSolverTypeFromName(name, v)) Fail(path, node, key + ": expected direct or ceres, got '" + name + "'");
  }
  void operator()(RenderMode* v) const {
    const std::string name = Scalar<std::string>(path, key, node, "points or splat");
    if (!RenderModeFromName(name, v)) Fail(path, node, key + ": expected points or splat, got '" + name + "'");
  }
  void operator()(std::vector<double>* v) const {
    if (!node.IsSequence()) Fail(path, node, key + ": expected a list of numbers like [2.0, 1.0]");
    v->clear();
    for (const YAML::Node& item : node) v->push_back(Scalar<double>(path, key, item, "a number"));
  }
};

void Apply(const std::string& path, const YAML::Node& map, const std::string& prefix, std::vector<ConfigKey>& keys) {
  for (const auto& entry : map) {
    const std::string key = prefix + entry.first.as<std::string>();
    const YAML::Node& value = entry.second;
    if (value.IsMap()) {
      Apply(path, value, key + ".", keys);
      continue;
    }
    const auto known = std::find_if(keys.begin(), keys.end(), [&](const ConfigKey& k) { return k.key == key; });
    if (known == keys.end()) {
      Fail(path, entry.first, "unknown key '" + key + "' (did you mean '" + NearestConfigKey(key) + "'?)");
    }
    std::visit(Setter{path, key, value}, known->value);
  }
}

struct Printer {
  std::ostream& s;
  void operator()(double* v) const { s << std::setprecision(10) << *v; }
  void operator()(int* v) const { s << *v; }
  void operator()(bool* v) const { s << (*v ? "true" : "false"); }
  void operator()(std::string* v) const { s << *v; }
  void operator()(LossFunctionType* v) const { s << LossFunctionTypeName(*v); }
  void operator()(VisualSolverType* v) const { s << VisualSolverTypeName(*v); }
  void operator()(RenderMode* v) const { s << RenderModeName(*v); }
  void operator()(std::vector<double>* v) const {
    s << "[";
    for (size_t i = 0; i < v->size(); ++i) s << (i ? ", " : "") << std::setprecision(10) << (*v)[i];
    s << "]";
  }
};

}  // namespace

std::string NearestConfigKey(const std::string& key) {
  RunOptions defaults;
  std::string best;
  size_t best_distance = std::numeric_limits<size_t>::max();
  for (const ConfigKey& k : ConfigKeys(&defaults)) {
    // A bare name ("alpha3") should find its section's key too.
    const std::string name = k.key.substr(k.key.find('.') + 1);
    const size_t d = std::min(EditDistance(key, k.key), EditDistance(key, name));
    if (d < best_distance) best_distance = d, best = k.key;
  }
  return best;
}

void ApplyConfigFile(const std::string& path, RunOptions* options) {
  RequireReadableFile(path, "the config file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw IoError(path + ": cannot open the config file");
  } catch (const YAML::ParserException& e) {
    throw FormatError(WhereInFile(path, e.mark.line + 1, "YAML syntax error: " + e.msg));
  }
  if (root.IsNull()) return;  // an empty config keeps the defaults
  if (!root.IsMap()) Fail(path, root, "expected a map of sections (lidar:, visual:, evaluation:, output:)");
  std::vector<ConfigKey> keys = ConfigKeys(options);
  Apply(path, root, "", keys);
  const std::string problem = options->Check();
  if (!problem.empty()) throw OptionError(path + ": " + problem);
}

std::string ConfigToYaml(const RunOptions& options) {
  RunOptions copy = options;
  std::ostringstream s;
  s << "# lvba run configuration: every key with its value (defaults unless overridden).\n";
  std::string section;
  for (const ConfigKey& k : ConfigKeys(&copy)) {
    const size_t dot = k.key.find('.');
    if (k.key.substr(0, dot) != section) {
      section = k.key.substr(0, dot);
      s << section << ":\n";
    }
    s << "  " << k.key.substr(dot + 1) << ": ";
    std::visit(Printer{s}, k.value);
    s << "  # " << k.help << "\n";
  }
  return s.str();
}

}  // namespace lvba
