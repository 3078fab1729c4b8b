// common_mode_probe DATASET [LEVEL] [SUPPORT_RADIUS]
//
// Why the visual BA's raw camera error is a common offset: at the ground-truth poses of
// a simulated recording (LiDAR at ground truth), how strongly does the photometric cost hold, and
// how hard does it push, a motion of *all* cameras together along the drive, sideways and up?
// Reports, from the blocks the visual BA would build at the true poses (no priors):
//   - information h and the Gauss-Newton shift -g/h along each axis, all blocks, plain squares;
//   - the same weighted as the solver weighs blocks (Huber per patch, the blocks above
//     outlier_factor times the median rms dropped), with a common rotation left free as well;
//   - per kind of block (plane facing the drive / ground / side; target ahead of or behind the
//     reference; local or global point) their g and h;
//   - the cost along the drive from -4 to +4 cm, and the blocks pushing hardest along it;
//   - with LVBA_PROBE_POSES=TUM_FILE (a solve's camera_poses.txt), each block's solver-weighted
//     cost at the truth against at those poses, per kind, and the blocks preferring them most.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geometry/timed_pose.h"
#include "pipeline/lidar_stage.h"
#include "pipeline/visual_stage.h"
#include "visual/photometric_cost.h"
#include "visual/scene_points.h"
#include "probe_dataset.h"

namespace lvba {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct Probe {
  VisualBAOptions options;
  int level = 0;
  VisualFrames frames;
  std::vector<Rigid3d> truth;  // cam_from_world
  std::vector<double> exposure;
  Eigen::Vector3d axes[3];     // along the drive, sideways, up (world)
};

// One photometric block at the true poses; g and h over the common motion: translations of every
// camera centre along axes[0..2], then rotations of every camera about its centre about them.
struct Block {
  std::string kind;
  std::shared_ptr<const ReferencePatch> patch;
  uint32_t ref = 0, target = 0;
  double distance = 0, rms = 0;
  Vector6d g;
  Matrix6d h;
};

std::string KindOf(const ScenePoint& sp, uint32_t target, const Eigen::Vector3d axes[3]) {
  std::string plane = "other";
  if (std::abs(sp.normal.dot(axes[2])) > 0.7) plane = "ground";
  else if (std::abs(sp.normal.dot(axes[0])) > 0.7) plane = "facing";
  else if (std::abs(sp.normal.dot(axes[1])) > 0.7) plane = "side";
  return plane + (target > sp.reference ? "/ahead" : "/behind") + (sp.global ? "/global" : "/local");
}

// Residuals of a block with every camera's centre moved by `shift` (world); false if it fails.
bool Residuals(const Probe& p, const Block& b, const Eigen::Vector3d& shift, std::vector<double>* r,
               Eigen::MatrixXd* d_ref = nullptr, Eigen::MatrixXd* d_target = nullptr) {
  Rigid3d ref = p.truth[b.ref], target = p.truth[b.target];
  ref.translation -= ref.rotation * shift;
  target.translation -= target.rotation * shift;
  double ref_block[7], target_block[7];
  PoseToBlock(ref, ref_block);
  PoseToBlock(target, target_block);
  const double* parameters[4] = {ref_block, target_block, &p.exposure[b.ref], &p.exposure[b.target]};
  const PhotometricCost cost(b.patch.get(), &p.frames.pyramids[b.target].Level(p.level), &p.frames.CameraOf(b.target), p.level,
                             p.options.photometric_sigma);
  r->resize(cost.num_residuals());
  if (d_ref == nullptr) return cost.Evaluate(parameters, r->data(), nullptr);
  Eigen::VectorXd d_eps_ref, d_eps_target;
  return cost.EvaluateTangent(parameters, r->data(), d_ref, d_target, &d_eps_ref, &d_eps_target);
}

std::vector<Block> CollectBlocks(const Probe& p, const Dataset& d) {
  std::vector<Block> blocks;
  for (const ScenePoint& sp : GenerateScenePoints(p.frames, p.truth, p.level, p.options)) {
    auto patch = std::make_shared<ReferencePatch>();
    if (!MakeReferencePatch(sp, p.truth[sp.reference], p.frames, p.level, p.options.patch_size, patch.get())) continue;
    for (uint32_t t : sp.targets) {
      Block b;
      b.kind = KindOf(sp, t, p.axes);
      b.patch = patch;
      b.ref = sp.reference, b.target = t;
      b.distance = (sp.point - d.ground_truth->world_from_cam[sp.reference].translation).norm();
      std::vector<double> residuals;
      Eigen::MatrixXd d_ref, d_target;
      if (!Residuals(p, b, Eigen::Vector3d::Zero(), &residuals, &d_ref, &d_target)) continue;
      const Eigen::Map<const Eigen::VectorXd> r(residuals.data(), residuals.size());
      Eigen::MatrixXd j(r.size(), 6);
      for (int a = 0; a < 3; ++a) {
        // Left perturbation (pose_manifold.h): moving a centre by c is the tangent translation
        // -R c; rotating a camera about its centre about world axis a is the tangent rotation R a.
        const Eigen::Vector3d ref_axis = p.truth[b.ref].rotation * p.axes[a];
        const Eigen::Vector3d target_axis = p.truth[t].rotation * p.axes[a];
        j.col(a) = -(d_ref.rightCols(3) * ref_axis + d_target.rightCols(3) * target_axis);
        j.col(3 + a) = d_ref.leftCols(3) * ref_axis + d_target.leftCols(3) * target_axis;
      }
      b.rms = std::sqrt(r.squaredNorm() / r.size());
      b.g = j.transpose() * r;
      b.h = j.transpose() * j;
      blocks.push_back(std::move(b));
    }
  }
  return blocks;
}

// The solver's outlier limit at the truth: outlier_factor times the median block rms.
double OutlierLimit(const Probe& p, const std::vector<Block>& blocks) {
  std::vector<double> rms;
  for (const Block& b : blocks) rms.push_back(b.rms);
  std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
  return p.options.outlier_factor * rms[rms.size() / 2];
}

// The solver's Huber loss of a block's squared norm `sq` over `n` residuals.
double HuberCost(const Probe& p, double sq, size_t n) {
  const double s2 = p.options.loss_scale * p.options.loss_scale * n;
  return sq <= s2 ? sq : 2 * std::sqrt(s2 * sq) - s2;
}

// The solver's weights: Huber on each patch's squared norm (loss_scale sigmas per residual), zero
// above the outlier limit.
double SolverWeight(const Probe& p, const Block& b, double limit) {
  if (b.rms > limit) return 0;
  return b.rms > p.options.loss_scale ? p.options.loss_scale / b.rms : 1.0;
}

void Report(const Probe& p, const std::vector<Block>& blocks) {
  const char* names[3] = {"along", "side", "up"};
  Vector6d g = Vector6d::Zero();
  Matrix6d h = Matrix6d::Zero();
  for (const Block& b : blocks) g += b.g, h += b.h;
  std::printf("%zu blocks at level %d, support radius %.2f m; plain squares, translation only:\n", blocks.size(), p.level,
              p.options.support_radius);
  for (int k = 0; k < 3; ++k) {
    std::printf("  %-5s: information %8.2f per cm^2, implied common shift %7.2f cm\n", names[k], h(k, k) * 1e-4,
                -100 * g[k] / h(k, k));
  }
  const double limit = OutlierLimit(p, blocks);
  Vector6d gw = Vector6d::Zero();
  Matrix6d hw = Matrix6d::Zero();
  for (const Block& b : blocks) {
    const double w = SolverWeight(p, b, limit);
    gw += w * b.g, hw += w * b.h;
  }
  const Vector6d step = -hw.ldlt().solve(gw);
  const Eigen::Matrix3d marginal = hw.topLeftCorner<3, 3>() - hw.topRightCorner<3, 3>() *
                                                                  hw.bottomRightCorner<3, 3>().ldlt().solve(hw.bottomLeftCorner<3, 3>());
  std::printf("weighted as the solver does (outliers above %.2f sigma rms), common rotation free:\n", limit);
  for (int k = 0; k < 3; ++k) {
    std::printf("  %-5s: information %8.2f per cm^2, implied shift %6.2f cm, rotation about it %6.3f deg\n", names[k],
                marginal(k, k) * 1e-4, 100 * step[k], step[3 + k] * 180 / M_PI);
  }

  std::map<std::string, std::pair<int, Vector6d>> by_kind;
  std::map<std::string, Matrix6d> h_by_kind;
  for (const Block& b : blocks) {
    auto& [count, gk] = by_kind.try_emplace(b.kind, 0, Vector6d::Zero()).first->second;
    ++count, gk += b.g;
    h_by_kind.try_emplace(b.kind, Matrix6d::Zero()).first->second += b.h;
  }
  std::printf("%-22s %6s | g per cm, h per cm^2 (plain): along | side | up\n", "kind", "blocks");
  for (const auto& [kind, entry] : by_kind) {
    const Matrix6d& hk = h_by_kind[kind];
    std::printf("%-22s %6d | %8.1f %7.2f | %8.1f %7.2f | %8.1f %7.2f\n", kind.c_str(), entry.first, entry.second[0] * 0.01,
                hk(0, 0) * 1e-4, entry.second[1] * 0.01, hk(1, 1) * 1e-4, entry.second[2] * 0.01, hk(2, 2) * 1e-4);
  }

  std::printf("cost (sum of squares) with every camera moved along the drive:\n");
  for (int step_mm = -40; step_mm <= 40; step_mm += 5) {
    double plain = 0, weighted = 0;
    for (const Block& b : blocks) {
      std::vector<double> r;
      if (!Residuals(p, b, 1e-3 * step_mm * p.axes[0], &r)) continue;
      double sq = 0;
      for (double v : r) sq += v * v;
      plain += sq;
      if (b.rms <= limit) weighted += HuberCost(p, sq, r.size());
    }
    std::printf("  %+5.1f cm: plain %12.1f  as weighted by the solver %12.1f\n", 0.1 * step_mm, plain, weighted);
  }

  std::vector<const Block*> order;
  for (const Block& b : blocks) order.push_back(&b);
  std::sort(order.begin(), order.end(), [](const Block* a, const Block* b) { return std::abs(a->g[0]) > std::abs(b->g[0]); });
  std::printf("hardest pushes along the drive (g > 0: towards moving all cameras back):\n");
  for (size_t i = 0; i < std::min<size_t>(15, order.size()); ++i) {
    const Block& b = *order[i];
    std::printf("  %-20s ref %3u target %3u  %5.1f m  rms %5.2f sigma  g %8.1f  h %8.1f\n", b.kind.c_str(), b.ref, b.target,
                b.distance, b.rms, b.g[0], b.h(0, 0));
  }
}

// Which blocks prefer another pose set (a solve's result) over the truth: the cost of each block
// at both, summed per kind, and the blocks that gain most.
void CompareWith(const Probe& p, const std::vector<Block>& blocks, const std::vector<TimedPose>& world_from_cam) {
  Probe q = p;
  for (size_t i = 0; i < q.truth.size(); ++i) q.truth[i] = world_from_cam.at(i).world_from_sensor.Inverse();
  const double limit = OutlierLimit(p, blocks);
  std::map<std::string, std::pair<double, int>> gain_by_kind;
  std::vector<std::pair<double, const Block*>> gains;
  double total = 0;
  for (const Block& b : blocks) {
    if (b.rms > limit) continue;  // the solver's outlier cut at the truth
    std::vector<double> r0, r1;
    if (!Residuals(p, b, Eigen::Vector3d::Zero(), &r0) || !Residuals(q, b, Eigen::Vector3d::Zero(), &r1)) continue;
    double s0 = 0, s1 = 0;
    for (double v : r0) s0 += v * v;
    for (double v : r1) s1 += v * v;
    s0 = HuberCost(p, s0, r0.size()), s1 = HuberCost(p, s1, r1.size());
    auto& e = gain_by_kind[b.kind];
    e.first += s0 - s1, e.second += 1;
    gains.push_back({s0 - s1, &b});
    total += s0 - s1;
  }
  std::printf("cost at the truth minus cost at the given poses (> 0: the block prefers the poses), total %.1f\n", total);
  for (const auto& [kind, e] : gain_by_kind) std::printf("  %-22s %6d blocks  gain %10.1f\n", kind.c_str(), e.second, e.first);
  std::sort(gains.begin(), gains.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (size_t i = 0; i < std::min<size_t>(25, gains.size()); ++i) {
    const Block& b = *gains[i].second;
    const Eigen::Vector2d px = p.frames.CameraOf(b.ref).ImgFromCam(p.truth[b.ref] * b.patch->point);
    std::printf("  gain %8.1f %-20s ref %3u target %3u  %5.1f m  rms %5.2f  px (%.0f, %.0f)  p (%.2f %.2f %.2f) n (%.2f %.2f %.2f)\n",
                gains[i].first, b.kind.c_str(), b.ref, b.target, b.distance, b.rms, px.x(), px.y(), b.patch->point.x(),
                b.patch->point.y(), b.patch->point.z(), b.patch->normal.x(), b.patch->normal.y(), b.patch->normal.z());
  }
}

int Main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: common_mode_probe DATASET [LEVEL] [SUPPORT_RADIUS]  (a simulated dataset: needs gt/)\n");
    return 2;
  }
  const std::optional<Dataset> loaded = LoadProbeDataset(argv[1]);
  if (!loaded) return 2;
  const Dataset& d = *loaded;
  Probe p;
  p.level = argc > 2 ? std::atoi(argv[2]) : 0;
  if (argc > 3) p.options.support_radius = std::atof(argv[3]);
  LidarStageOptions lidar_options;
  lidar_options.skip_ba = true;  // the input LiDAR poses: ground truth when simulated without drift
  const LidarStageResult lidar = RunLidarStage(d, lidar_options);
  p.frames = LoadVisualFrames(d, lidar, p.options);
  const GroundTruth& gt = *d.ground_truth;
  const size_t n = d.camera_frames.size();
  for (size_t i = 0; i < n; ++i) {
    p.truth.push_back(gt.world_from_cam[i].Inverse());
    p.exposure.push_back(gt.exposures.at(d.camera_frames[i].name) / gt.exposures.at(d.camera_frames[0].name));
  }
  p.axes[0] = (gt.world_from_cam[n - 1].translation - gt.world_from_cam[0].translation).normalized();
  p.axes[2] = Eigen::Vector3d::UnitZ();
  p.axes[1] = p.axes[2].cross(p.axes[0]).normalized();
  const std::vector<Block> blocks = CollectBlocks(p, d);
  Report(p, blocks);
  if (const char* other = std::getenv("LVBA_PROBE_POSES")) CompareWith(p, blocks, ReadTumFile(other));
  return 0;
}

}  // namespace
}  // namespace lvba

int main(int argc, char** argv) { return lvba::Main(argc, argv); }
