#include "visual/visual_ba.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <omp.h>
#include <stdexcept>

#include "util/progress.h"
#include "visual/direct_solver.h"
#include "visual/photometric_noise.h"
#include "visual/pose_manifold.h"
#include "visual/pose_prior.h"
#include "visual/rig_shots.h"
#include "util/parallel_for.h"

namespace lvba {
namespace {

// MakeCommonOffsetPriorCost over each run of common_offset_window consecutive free images.
template <typename Backend>
void AddCommonOffsetPriors(const VisualBAOptions& options, const std::vector<Rigid3d>& priors,
                           const std::vector<image_t>& free, std::vector<std::array<double, 7>>& poses,
                           double* correction, Backend& problem) {
  const size_t window = options.common_offset_window > 0 ? size_t(options.common_offset_window) : free.size();
  for (size_t begin = 0; begin < free.size(); begin += window) {
    // A short last run joins the one before it rather than standing on a few frames.
    size_t end = std::min(free.size(), begin + window);
    if (free.size() - end < window / 2) end = free.size();
    std::vector<Rigid3d> run_priors;
    std::vector<double*> blocks;
    for (size_t k = begin; k < end; ++k) {
      run_priors.push_back(priors[free[k]]);
      blocks.push_back(poses[free[k]].data());
    }
    blocks.push_back(correction);
    // Saturating at twice the per-frame prior sigma: a frame that far off is not part of the
    // common offset (pose_prior.h).
    problem.Add(MakeCommonOffsetPriorCost(run_priors, options.common_offset_prior_m, 2.0 * options.prior_translation_m),
                nullptr, blocks);
    if (end == free.size()) break;
  }
}

// Positions into `images` of the images that move as one: RigShotGroups over their shots and
// cameras.
std::vector<std::vector<size_t>> ShotGroupsOf(const VisualFrames& frames, const std::vector<image_t>& images) {
  std::vector<uint32_t> shots, cameras;
  for (image_t id : images) shots.push_back(frames.shots.at(id)), cameras.push_back(frames.CameraOf(id).camera_id);
  return RigShotGroups(shots, cameras);
}

// Outlier rejection, a step of its own between two solves: removes the photometric blocks whose
// cost is above factor^2 times the median block cost (their `cost` becomes null); returns how
// many it removed.
template <typename Backend, typename Block>
size_t RemoveOutlierBlocks(double factor, std::vector<Block>& blocks, Backend* problem,
                           std::vector<size_t>* blocks_per_image) {
  if (blocks.empty()) return 0;
  std::vector<double> costs(blocks.size());
  for (size_t b = 0; b < blocks.size(); ++b) costs[b] = problem->BlockCost(blocks[b].id);
  std::vector<double> sorted = costs;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double limit = factor * factor * sorted[sorted.size() / 2];
  size_t removed = 0;
  for (size_t b = 0; b < blocks.size(); ++b) {
    if (costs[b] > limit) {
      problem->Remove(blocks[b].id);
      blocks[b].cost = nullptr;  // Ceres deletes a removed block's cost
      --(*blocks_per_image)[blocks[b].ref], --(*blocks_per_image)[blocks[b].target];
      ++removed;
    }
  }
  return removed;
}

// The two solvers behind one face, so that the problem is built once (DirectProblem mirrors
// ceres::Problem; direct_solver.h).
class CeresBackend {
 public:
  using Id = ceres::ResidualBlockId;
  CeresBackend() : problem_(Options()) {}
  void AddPose(double* x) { problem_.AddParameterBlock(x, 7, &manifold_); }
  void AddScalar(double* x) { problem_.AddParameterBlock(x, 1); }
  bool Has(double* x) const { return problem_.HasParameterBlock(x); }
  void SetConstant(double* x) { problem_.SetParameterBlockConstant(x); }
  Id Add(ceres::CostFunction* cost, ceres::LossFunction* loss, const std::vector<double*>& blocks) {
    return problem_.AddResidualBlock(cost, loss, blocks);
  }
  void Remove(Id id) { problem_.RemoveResidualBlock(id); }
  double BlockCost(Id id) {
    double c = 0;
    problem_.EvaluateResidualBlock(id, false, &c, nullptr, nullptr);
    return c;
  }
  DirectSolverSummary Solve(const VisualBAOptions& o) {
    ceres::Solver::Options solver;
    solver.minimizer_type = ceres::TRUST_REGION;
    solver.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    // Sparse even for few images: a dense solver would store the Jacobian densely (residuals x
    // all pose parameters), gigabytes for a few dozen frames.
    solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    solver.max_num_iterations = o.max_lm_iterations;
    solver.num_threads = omp_get_max_threads();
    solver.function_tolerance = o.function_tolerance;
    solver.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem_, &summary);
    DirectSolverSummary s;
    s.initial_cost = summary.initial_cost, s.final_cost = summary.final_cost;
    s.iterations = static_cast<int>(summary.iterations.size()), s.successful_steps = summary.num_successful_steps;
    return s;
  }
  Eigen::MatrixXd TangentCovariance(double* x) {
    ceres::Covariance::Options o;
    o.algorithm_type = ceres::SPARSE_QR;
    o.num_threads = omp_get_max_threads();
    ceres::Covariance covariance(o);
    if (!covariance.Compute(std::vector<std::pair<const double*, const double*>>{{x, x}}, &problem_)) return {};
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> c;
    if (!covariance.GetCovarianceBlockInTangentSpace(x, x, c.data())) return {};
    return c;
  }

 private:
  static ceres::Problem::Options Options() {
    ceres::Problem::Options o;
    o.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    return o;
  }
  CamFromWorldManifold manifold_;
  ceres::Problem problem_;
};

class DirectBackend {
 public:
  using Id = size_t;
  void AddPose(double* x) { problem_.AddParameterBlock(x, true); }
  void AddScalar(double* x) { problem_.AddParameterBlock(x, false); }
  bool Has(double* x) const { return problem_.HasParameterBlock(x); }
  void SetConstant(double* x) { problem_.SetParameterBlockConstant(x); }
  Id Add(ceres::CostFunction* cost, ceres::LossFunction* loss, const std::vector<double*>& blocks) {
    return problem_.AddResidualBlock(cost, loss, blocks);
  }
  void Remove(Id id) { problem_.RemoveResidualBlock(id); }
  double BlockCost(Id id) const { return problem_.ResidualBlockCost(id); }
  DirectSolverSummary Solve(const VisualBAOptions& o) {
    DirectSolverOptions d;
    d.max_iterations = o.max_lm_iterations;
    d.function_tolerance = o.function_tolerance;
    return problem_.Solve(d);
  }
  Eigen::MatrixXd TangentCovariance(double* x) { return problem_.TangentCovariance(x); }

 private:
  DirectProblem problem_;
};

// Each point's error: the RMS over its patch's pixels, channels and targets of the radiance
// difference I_t / eps_t - C / eps_r at the solution, in 8-bit levels (where COLMAP puts the mean
// reprojection error in pixels). The cost's residual is that difference times w / sigma. Blocks
// removed as outliers are judged too (their cost was deleted with them: `make_cost` rebuilds it).
template <typename Pair, typename Block, typename MakeCost>
void SetPointErrors(const std::vector<Pair>& pairs, const std::vector<Block>& blocks, const MakeCost& make_cost,
                    double sigma, const std::vector<std::array<double, 7>>& poses, const std::vector<double>& exposures,
                    Reconstruction* rec) {
  std::vector<double> squares(blocks.size(), 0.0);
  std::vector<size_t> counts(blocks.size(), 0);
  ParallelFor(static_cast<long>(blocks.size()), [&](long b) {
    const Pair& p = pairs[b];
    std::unique_ptr<PhotometricCost> removed;
    const PhotometricCost* cost = blocks[b].cost;
    if (cost == nullptr) removed.reset(make_cost(p, sigma)), cost = removed.get();
    const double* parameters[] = {poses[p.ref].data(), poses[p.target].data(), &exposures[p.ref], &exposures[p.target]};
    std::vector<double> residuals(cost->num_residuals());
    if (!cost->Evaluate(parameters, residuals.data(), nullptr)) return;
    const double w = 1.0 / std::sqrt(1.0 / (exposures[p.ref] * exposures[p.ref]) +
                                      1.0 / (exposures[p.target] * exposures[p.target]));
    for (double r : residuals) squares[b] += (r / w) * (r / w);
    counts[b] = residuals.size();
  }, 64);
  std::map<point3D_t, std::pair<double, size_t>> point_squares;
  for (size_t b = 0; b < blocks.size(); ++b) {
    auto& [sum, count] = point_squares[pairs[b].point];
    sum += squares[b], count += counts[b];
  }
  for (const auto& [pid, sum_count] : point_squares) {
    if (sum_count.second > 0) rec->GetPoint3D(pid).error = sigma * std::sqrt(sum_count.first / double(sum_count.second));
  }
}

}  // namespace

std::string VisualBAConfig::Check(const Reconstruction& reconstruction) const {
  if (frames == nullptr) return "config.frames is not set";
  for (const auto& [id, image] : reconstruction.Images()) {
    if (id >= frames->pyramids.size()) return "image " + std::to_string(id) + " has no pyramid in config.frames";
    if (id >= priors.size()) return "image " + std::to_string(id) + " has no prior in config.priors";
    if (level < 0 || level >= frames->pyramids[id].NumLevels()) return "config.level " + std::to_string(level) + " is not a pyramid level";
  }
  return "";
}

template <typename Backend>
AdjusterReport PhotometricBundleAdjuster::SolveWith(Reconstruction* rec) const {
  const VisualFrames& frames = *config_.frames;
  const int level = config_.level;
  const std::vector<Rigid3d>& priors = config_.priors;
  AdjusterReport report;
  // Per-image arrays are indexed by image id, which need not run 0..n-1 (a COLMAP model starts at
  // 1, a subset of frames leaves gaps): sized by the largest id.
  size_t n = 0;
  for (const auto& [id, image] : rec->Images()) n = std::max<size_t>(n, size_t(id) + 1);
  std::vector<std::array<double, 7>> poses(n);
  std::vector<double> exposures(n);
  for (const auto& [id, image] : rec->Images()) {
    PoseToBlock(image.cam_from_world, poses[id].data());
    exposures[id] = image.exposure;
  }
  // Reference patches (colours fixed for this solve).
  std::vector<std::pair<point3D_t, std::unique_ptr<ReferencePatch>>> patches;
  for (const auto& [pid, point] : rec->Points3D()) {
    if (point.track.size() < 2 || !point.normal) continue;
    ScenePoint sp;
    sp.point = point.xyz;
    sp.normal = *point.normal;
    sp.reference = point.track[0].image_id;
    auto patch = std::make_unique<ReferencePatch>();
    if (!MakeReferencePatch(sp, rec->GetImage(sp.reference).cam_from_world, frames, level, options_.patch_size, patch.get())) continue;
    patches.emplace_back(pid, std::move(patch));
  }
  struct Pair {
    const ReferencePatch* patch;
    point3D_t point;
    image_t ref, target;
  };
  std::vector<Pair> pairs;
  for (const auto& [pid, patch] : patches) {
    const Point3D& point = rec->GetPoint3D(pid);
    const image_t ref = point.track[0].image_id;
    for (size_t k = 1; k < point.track.size(); ++k) {
      const image_t target = point.track[k].image_id;
      if (config_.images.count(ref) && config_.images.count(target)) pairs.push_back({patch.get(), pid, ref, target});
    }
  }
  auto make_cost = [&](const Pair& p, double sigma) {
    return new PhotometricCost(p.patch, &frames.pyramids[p.target].Level(level), &frames.CameraOf(p.target), level, sigma);
  };
  report.noise.sigma = report.noise.residual_spread = options_.photometric_sigma;
  if (options_.measure_photometric_noise && !pairs.empty()) {
    std::vector<std::unique_ptr<PhotometricCost>> unit(pairs.size());
    std::vector<const PhotometricCost*> costs(pairs.size());
    std::vector<std::vector<const double*>> parameters(pairs.size());
    for (size_t b = 0; b < pairs.size(); ++b) {
      unit[b].reset(make_cost(pairs[b], 1.0));
      costs[b] = unit[b].get();
      const Pair& p = pairs[b];
      parameters[b] = {poses[p.ref].data(), poses[p.target].data(), &exposures[p.ref], &exposures[p.target]};
    }
    report.noise = EstimatePhotometricNoise(costs, parameters, options_.photometric_sigma);
  }
  const double spread_in_sigmas = report.noise.residual_spread / report.noise.sigma;
  Backend problem;
  struct Block {
    typename Backend::Id id;
    image_t ref, target;
    const PhotometricCost* cost;  // owned by the problem
  };
  std::vector<Block> blocks;
  // A rigid rig: every image of a shot follows the shot's leader at the relative pose of their
  // priors, corrected by its camera's rig correction E (pose_prior.h's MakeRigTieCost), one per
  // follower camera and shared by all shots.
  std::set<image_t> followers;
  std::map<camera_t, std::array<double, 7>> rig_corrections;
  if (options_.rig_rigid) {
    // The leader is the image of the rig's first camera, so D is that camera's correction.
    const std::vector<image_t> images(config_.images.begin(), config_.images.end());
    std::map<image_t, image_t> leader_of;
    for (const std::vector<size_t>& group : ShotGroupsOf(frames, images)) {
      for (size_t k : group) leader_of[images[k]] = images[group[0]];
    }
    for (image_t id : images) {
      const image_t leader = leader_of.at(id);
      if (leader == id) continue;
      const camera_t camera = frames.CameraOf(id).camera_id;
      auto [e, added] = rig_corrections.try_emplace(camera);
      if (added) {
        auto known = config_.rig_corrections.find(camera);
        PoseToBlock(known == config_.rig_corrections.end() ? Rigid3d() : known->second, e->second.data());
        problem.AddPose(e->second.data());
        problem.Add(MakeCorrectionPriorCost(options_.rig_prior_deg * M_PI / 180, options_.rig_prior_m), nullptr,
                    {e->second.data()});
      }
      problem.AddPose(poses[id].data()), problem.AddPose(poses[leader].data());
      problem.Add(MakeRigTieCost(priors[id] * priors[leader].Inverse(), options_.rig_tie_deg * M_PI / 180,
                                 options_.rig_tie_m),
                  nullptr, {poses[id].data(), poses[leader].data(), e->second.data()});
      followers.insert(id);
    }
  }
  for (const Pair& p : pairs) {
    for (image_t id : {p.ref, p.target}) problem.AddPose(poses[id].data()), problem.AddScalar(&exposures[id]);
    auto* cost = make_cost(p, report.noise.sigma);
    const auto id = problem.Add(cost, options_.CreateLossFunction(cost->num_residuals(), spread_in_sigmas),
                                {poses[p.ref].data(), poses[p.target].data(), &exposures[p.ref], &exposures[p.target]});
    blocks.push_back({id, p.ref, p.target, cost});
  }
  report.residual_blocks = blocks.size();
  report.blocks_per_image.assign(n, 0);
  for (const Block& b : blocks) ++report.blocks_per_image[b.ref], ++report.blocks_per_image[b.target];
  std::array<double, 7> correction;
  PoseToBlock(config_.prior_correction, correction.data());
  report.prior_correction = config_.prior_correction;
  std::vector<image_t> free;  // config.images is ordered by id, i.e. by time
  for (image_t id : config_.images) {
    if (!problem.Has(poses[id].data())) continue;
    if (followers.count(id)) {
      // A shot has one pose, and one prior: its leader's (D is the rig's correction, in the
      // leader camera's frame).
      if (config_.constant_exposures.count(id) && problem.Has(&exposures[id])) problem.SetConstant(&exposures[id]);
      continue;
    }
    problem.AddPose(correction.data());
    problem.Add(MakeCorrectedPosePriorCost(priors[id], options_.prior_rotation_deg * M_PI / 180, options_.prior_translation_m),
                nullptr, {poses[id].data(), correction.data()});
    if (config_.constant_poses.count(id)) {
      problem.SetConstant(poses[id].data());
    } else {
      free.push_back(id);
    }
    // Exposures stay in PhotometricCost's valid range by the cost refusing to evaluate outside it
    // (a rejected LM step), not by bounds: with bounds Ceres adds a projected line search with
    // gradient evaluations to every iteration (profile in BENCHMARKS.md).
    if (config_.constant_exposures.count(id) && problem.Has(&exposures[id])) problem.SetConstant(&exposures[id]);
  }
  if (problem.Has(correction.data())) {
    if (options_.estimate_extrinsic_correction) {
      problem.Add(MakeCorrectionPriorCost(options_.extrinsic_prior_deg * M_PI / 180, options_.extrinsic_prior_m), nullptr,
                  {correction.data()});
    } else {
      problem.SetConstant(correction.data());
    }
    AddCommonOffsetPriors(options_, priors, free, poses, correction.data(), problem);
  }
  if (blocks.empty()) return report;
  DirectSolverSummary summary = problem.Solve(options_);
  report.initial_cost = summary.initial_cost;
  report.iterations = summary.successful_steps;
  report.outlier_blocks = RemoveOutlierBlocks(options_.outlier_factor, blocks, &problem, &report.blocks_per_image);
  if (report.outlier_blocks > 0) {
    summary = problem.Solve(options_);
    report.iterations += summary.successful_steps;
  }
  report.final_cost = summary.final_cost;
  if (config_.correction_covariance && options_.estimate_extrinsic_correction && problem.Has(correction.data())) {
    const Eigen::MatrixXd covariance = problem.TangentCovariance(correction.data());
    if (covariance.rows() == 6) report.correction_covariance = covariance;
  }
  if (config_.correction_covariance) {
    for (auto& [camera, e] : rig_corrections) {
      const Eigen::MatrixXd covariance = problem.TangentCovariance(e.data());
      if (covariance.rows() == 6) report.rig_correction_covariances[camera] = covariance;
    }
  }
  SetPointErrors(pairs, blocks, make_cost, report.noise.sigma, poses, exposures, rec);
  report.prior_correction = BlockToPose(correction.data());
  for (const auto& [camera, e] : rig_corrections) report.rig_corrections[camera] = BlockToPose(e.data());
  for (image_t id : config_.images) {
    Image& image = rec->GetImage(id);
    image.cam_from_world = BlockToPose(poses[id].data());
    image.exposure = exposures[id];
  }
  return report;
}

AdjusterReport PhotometricBundleAdjuster::Solve(Reconstruction* rec) const {
  for (const std::string& problem : {options_.Check(), config_.Check(*rec)}) {
    if (!problem.empty()) throw std::invalid_argument("PhotometricBundleAdjuster: " + problem);
  }
  if (options_.solver == VisualSolverType::kCeres) return SolveWith<CeresBackend>(rec);
  return SolveWith<DirectBackend>(rec);
}

Reconstruction ScenePointsToReconstruction(const std::vector<ScenePoint>& points, const std::vector<const Camera*>& cameras,
                                           const std::vector<Rigid3d>& cam_from_world, const std::vector<double>& exposures,
                                           const std::vector<std::string>& names) {
  Reconstruction rec;
  for (size_t i = 0; i < cam_from_world.size(); ++i) {
    if (!rec.ExistsCamera(cameras[i]->camera_id)) rec.AddCamera(*cameras[i]);
    Image image;
    image.image_id = static_cast<image_t>(i);
    image.name = names[i];
    image.camera_id = cameras[i]->camera_id;
    image.cam_from_world = cam_from_world[i];
    image.exposure = exposures[i];
    rec.AddImage(image);
  }
  for (const ScenePoint& sp : points) {
    Point3D point;
    point.xyz = sp.point;
    point.normal = sp.normal;
    point.error = 0;
    std::vector<uint32_t> frames = {sp.reference};
    frames.insert(frames.end(), sp.targets.begin(), sp.targets.end());
    for (uint32_t f : frames) {
      Image& image = rec.GetImage(f);
      Point2D p2;
      p2.xy = cameras[f]->ImgFromCam(image.cam_from_world * sp.point);
      point.track.push_back({f, static_cast<point2D_t>(image.points2D.size())});
      image.points2D.push_back(p2);
    }
    rec.AddPoint3D(point);
  }
  return rec;
}

VisualBAResult RunVisualBA(const VisualFrames& frames, const std::vector<Rigid3d>& initial,
                           const std::vector<Rigid3d>& priors, const VisualBAOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw std::invalid_argument("RunVisualBA: " + problem);
  if (priors.size() != initial.size() || (!frames.pyramids.empty() && frames.pyramids.size() != initial.size())) {
    throw std::invalid_argument("RunVisualBA: one prior and one image pyramid per initial pose");
  }
  VisualBAResult result;
  const size_t n = initial.size();
  result.cam_from_world = initial;
  result.exposures.assign(n, 1.0);
  std::vector<std::string> names(n);
  for (size_t i = 0; i < n; ++i) names[i] = std::to_string(i);
  VisualBAConfig config;
  for (size_t i = 0; i < n; ++i) {
    config.images.insert(static_cast<image_t>(i));
    if (!options.estimate_exposure || i == 0) config.constant_exposures.insert(static_cast<image_t>(i));
  }
  config.frames = &frames;
  config.priors = priors;
  const int top = std::min(options.pyramid_levels, frames.pyramids.empty() ? 1 : frames.pyramids[0].NumLevels()) - 1;
  Progress progress("visual ba: level x outer iteration", size_t(top + 1) * options.outer_iterations);
  bool first = true;
  std::optional<Eigen::Matrix<double, 6, 6>> correction_covariance;  // of the last solve
  std::map<camera_t, Eigen::Matrix<double, 6, 6>> rig_correction_covariances;
  for (int level = top; level >= 0; --level) {
    for (int outer = 0; outer < options.outer_iterations; ++outer) {
      const std::vector<ScenePoint> points = GenerateScenePoints(frames, result.cam_from_world, level, options);
      Reconstruction rec = ScenePointsToReconstruction(points, frames.cameras, result.cam_from_world, result.exposures, names);
      config.level = level;
      config.prior_correction = result.prior_correction;
      config.rig_corrections = result.rig_corrections;
      config.correction_covariance = level == 0 && outer + 1 == options.outer_iterations;  // the last solve
      const AdjusterReport report = PhotometricBundleAdjuster(options, config).Solve(&rec);
      result.prior_correction = report.prior_correction;
      result.rig_corrections = report.rig_corrections;
      if (first) result.initial_cost = report.initial_cost, first = false;
      result.final_cost = report.final_cost;
      result.noise = report.noise;
      correction_covariance = report.correction_covariance;
      rig_correction_covariances = report.rig_correction_covariances;
      result.iterations += report.iterations;
      result.local_points = points.size();
      result.global_points = std::count_if(points.begin(), points.end(), [](const ScenePoint& p) { return p.global; });
      result.residual_blocks = report.residual_blocks - report.outlier_blocks;
      for (const auto& [id, image] : rec.Images()) {
        result.cam_from_world[id] = image.cam_from_world;
        result.exposures[id] = image.exposure;
      }
      result.scene = std::move(rec);
      progress.Tick();
    }
  }
  // The images that move as one: a rigid rig's shots (leader first), else each image alone.
  std::vector<std::vector<size_t>> groups;
  if (options.rig_rigid && !frames.shots.empty()) {
    std::vector<image_t> all(n);
    std::iota(all.begin(), all.end(), image_t(0));
    groups = ShotGroupsOf(frames, all);
  } else {
    for (size_t i = 0; i < n; ++i) groups.push_back({i});
  }
  // D and each E are kept only as far as the data ask for them (correction_evidence.h).
  bool followers_moved = false;
  for (const auto& [camera, covariance] : rig_correction_covariances) {
    const CorrectionEvidence e = WeighCorrection(result.rig_corrections.at(camera), covariance,
                                                 options.extrinsic_min_chi2, options.extrinsic_shrink);
    result.rig_correction_evidence[camera] = e;
    if (e.kept < 1) {
      result.rig_corrections[camera] = e.Applied();
      followers_moved = true;
    }
  }
  if (correction_covariance) {
    const CorrectionEvidence e = WeighCorrection(result.prior_correction, *correction_covariance,
                                                 options.extrinsic_min_chi2, options.extrinsic_shrink);
    result.correction_evidence = e;
    if (e.kept < 1) {
      const Rigid3d applied = e.Applied();
      const Rigid3d change = applied * result.prior_correction.Inverse();
      for (Rigid3d& pose : result.cam_from_world) pose = change * pose;
      result.prior_correction = applied;
      followers_moved = true;
    }
  }
  if (followers_moved) {
    // D acts in a rigid shot's leader frame and E between leader and follower: the other images
    // of a shot follow their leader again.
    for (const std::vector<size_t>& group : groups) {
      for (size_t k = 1; k < group.size(); ++k) {
        const size_t i = group[k], leader = group[0];
        auto e = result.rig_corrections.find(frames.CameraOf(i).camera_id);
        const Rigid3d rig = e == result.rig_corrections.end() ? Rigid3d() : e->second;
        result.cam_from_world[i] = rig * priors[i] * priors[leader].Inverse() * result.cam_from_world[leader];
      }
    }
  }
  // Guards: implausible motion or too few residuals keep the input pose.
  const std::vector<size_t> blocks = [&] {
    std::vector<size_t> b(n, 0);
    for (const auto& [pid, point] : result.scene.Points3D()) {
      for (const TrackElement& el : point.track) ++b[el.image_id];
    }
    return b;
  }();
  if (result.residual_blocks == 0) {
    // One clear warning instead of one per frame: there was nothing to optimise anywhere.
    result.cam_from_world = initial;
    result.exposures.assign(n, 1.0);
    result.flagged_frames.resize(n);
    std::iota(result.flagged_frames.begin(), result.flagged_frames.end(), 0u);
    result.nothing_to_optimise = "visual ba: no scene point is seen by two frames (textureless images, or no LiDAR "
                                 "plane points): input camera poses kept, exposures 1";
    result.warnings.push_back(result.nothing_to_optimise);
    return result;
  }
  // A rigid rig's shot is judged and kept as one (its images moved together): the largest motion
  // of its images, their observations summed.
  for (const std::vector<size_t>& group : groups) {
    double moved = 0, turned = 0;
    size_t observations = 0;
    for (size_t i : group) {
      moved = std::max(moved, TranslationDifference(result.cam_from_world[i].Inverse(), initial[i].Inverse()));
      turned = std::max(turned, RotationDifferenceDeg(result.cam_from_world[i].rotation, initial[i].rotation));
      observations += blocks[i];
    }
    if (moved <= options.max_pose_change_m && turned <= options.max_pose_change_deg &&
        static_cast<int>(observations) >= options.min_residuals_per_frame) {
      continue;
    }
    for (size_t i : group) {
      result.cam_from_world[i] = initial[i];
      result.flagged_frames.push_back(static_cast<uint32_t>(i));
      result.warnings.push_back("visual ba: frame " + std::to_string(i) + " kept its input pose (moved " +
                                std::to_string(moved) + " m / " + std::to_string(turned) + " deg, " +
                                std::to_string(observations) + " observations)");
    }
  }
  return result;
}

}  // namespace lvba
