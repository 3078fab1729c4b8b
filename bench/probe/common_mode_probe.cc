// common_mode_probe DATASET [LEVEL] [SUPPORT_RADIUS]
//
// Why the visual BA's raw camera error is a common offset (issue 6): at the ground-truth poses of
// a simulated recording (LiDAR at ground truth), how strongly does the photometric cost hold, and
// how hard does it push, a shift of *all* cameras together along the drive, sideways and up?
// Prints, per kind of block (plane facing the drive / ground / side; target ahead of or behind
// the reference; local or global point): the gradient g and Gauss-Newton information h of the
// summed squared residuals along each common shift, the shift -g/h they imply on their own, and
// the blocks pushing hardest along the drive. No robust loss and no priors: this is the raw
// photometric evidence the solver weighs against the pose priors.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "dataset/dataset_loader.h"
#include "geometry/timed_pose.h"
#include "image/image_io.h"
#include "pipeline/lidar_stage.h"
#include "visual/photometric_cost.h"
#include "visual/scene_points.h"

namespace lvba {
namespace {

struct Evidence {
  double g[3] = {0, 0, 0}, h[3] = {0, 0, 0};  // per metre and per square metre
  int blocks = 0;
};

std::string KindOf(const ScenePoint& sp, uint32_t target, const Eigen::Vector3d axes[3]) {
  std::string plane = "other";
  if (std::abs(sp.normal.dot(axes[2])) > 0.7) plane = "ground";
  else if (std::abs(sp.normal.dot(axes[0])) > 0.7) plane = "facing";
  else if (std::abs(sp.normal.dot(axes[1])) > 0.7) plane = "side";
  return plane + (target > sp.reference ? "/ahead" : "/behind") + (sp.global ? "/global" : "/local");
}

int Main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: common_mode_probe DATASET [LEVEL] [SUPPORT_RADIUS]  (a simulated dataset: needs gt/)\n");
    return 2;
  }
  DatasetLoadOptions load;
  load.select_keyframes = false;
  const Dataset d = LoadDataset(argv[1], load);
  if (!d.ground_truth) {
    std::fprintf(stderr, "%s: no ground truth (gt/)\n", argv[1]);
    return 2;
  }
  const int level = argc > 2 ? std::atoi(argv[2]) : 0;
  VisualBAOptions o;
  if (argc > 3) o.support_radius = std::atof(argv[3]);
  LidarStageOptions lo;
  lo.skip_ba = true;  // the input LiDAR poses: ground truth when simulated without drift
  const LidarStageResult lidar = RunLidarStage(d, lo);
  const size_t n = d.camera_frames.size();
  VisualFrames frames;
  frames.camera = &d.rig.camera;
  frames.plane_points = &lidar.plane_points;
  frames.visibility = lidar.visibility.get();
  std::vector<TimedPose> trajectory;
  for (size_t j = 0; j < d.lidar_frames.size(); ++j) trajectory.push_back({d.lidar_frames[j].timestamp, lidar.world_from_lidar[j]});
  std::vector<Rigid3d> truth(n);
  std::vector<double> exposure(n);
  const GroundTruth& gt = *d.ground_truth;
  for (size_t i = 0; i < n; ++i) {
    frames.pyramids.emplace_back(ReadImageRgb8(d.camera_frames[i].image_path), o.pyramid_levels, o.image_blur_sigma);
    frames.nearest_lidar.push_back(static_cast<uint32_t>(NearestPoseIndex(trajectory, d.camera_frames[i].timestamp)));
    truth[i] = gt.world_from_cam[i].Inverse();
    exposure[i] = gt.exposures.at(d.camera_frames[i].name) / gt.exposures.at(d.camera_frames[0].name);
  }
  const Eigen::Vector3d along = (gt.world_from_cam[n - 1].translation - gt.world_from_cam[0].translation).normalized();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d axes[3] = {along, up.cross(along).normalized(), up};

  std::map<std::string, Evidence> by_kind;
  Evidence all;
  struct Push {
    double g;
    std::string what;
  };
  std::vector<Push> pushes;
  // Per block: rms and the along-drive g, h, for the robust estimate below.
  struct Along {
    double rms, g, h;
  };
  std::vector<Along> along_blocks;
  for (const ScenePoint& sp : GenerateScenePoints(frames, truth, level, o)) {
    ReferencePatch patch;
    if (!MakeReferencePatch(sp, truth[sp.reference], frames, level, o.patch_size, &patch)) continue;
    for (uint32_t t : sp.targets) {
      const PhotometricCost cost(&patch, &frames.pyramids[t].Level(level), frames.camera, level, o.photometric_sigma);
      double ref_block[7], target_block[7];
      PoseToBlock(truth[sp.reference], ref_block);
      PoseToBlock(truth[t], target_block);
      const double* parameters[4] = {ref_block, target_block, &exposure[sp.reference], &exposure[t]};
      std::vector<double> residuals(cost.num_residuals());
      Eigen::MatrixXd d_ref, d_target;
      Eigen::VectorXd d_eps_ref, d_eps_target;
      if (!cost.EvaluateTangent(parameters, residuals.data(), &d_ref, &d_target, &d_eps_ref, &d_eps_target)) continue;
      const Eigen::Map<const Eigen::VectorXd> r(residuals.data(), residuals.size());
      const std::string kind = KindOf(sp, t, axes);
      Evidence& e = by_kind[kind];
      ++e.blocks, ++all.blocks;
      for (int k = 0; k < 3; ++k) {
        // Moving a camera centre by c is the tangent translation -R c (left perturbation, pose_manifold.h).
        const Eigen::VectorXd dr = d_ref.rightCols(3) * (-(truth[sp.reference].rotation * axes[k])) +
                                   d_target.rightCols(3) * (-(truth[t].rotation * axes[k]));
        const double g = r.dot(dr), h = dr.squaredNorm();
        e.g[k] += g, e.h[k] += h, all.g[k] += g, all.h[k] += h;
        if (k != 0) continue;
        along_blocks.push_back({std::sqrt(r.squaredNorm() / r.size()), g, h});
        char line[200];
        std::snprintf(line, sizeof(line), "%-20s ref %3u target %3u  %5.1f m  rms %5.2f sigma  g %8.1f  h %8.1f", kind.c_str(),
                      sp.reference, t, (sp.point - gt.world_from_cam[sp.reference].translation).norm(),
                      std::sqrt(r.squaredNorm() / r.size()), g, h);
        pushes.push_back({g, line});
      }
    }
  }
  const char* names[3] = {"along", "side", "up"};
  std::printf("%d blocks at level %d, support radius %.2f m\n", all.blocks, level, o.support_radius);
  for (int k = 0; k < 3; ++k) {
    std::printf("  %-5s: information %8.2f per cm^2, implied common shift %6.2f cm\n", names[k], all.h[k] * 1e-4,
                all.h[k] > 0 ? -100 * all.g[k] / all.h[k] : 0.0);
  }
  // As the solver weighs them: Huber per patch (weight loss_scale / rms above loss_scale), then
  // without the blocks above outlier_factor times the median rms.
  std::vector<double> rms;
  for (const Along& a : along_blocks) rms.push_back(a.rms);
  std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
  const double limit = o.outlier_factor * rms[rms.size() / 2];
  double g_robust = 0, h_robust = 0;
  for (const Along& a : along_blocks) {
    if (a.rms > limit) continue;
    const double w = a.rms > o.loss_scale ? o.loss_scale / a.rms : 1.0;
    g_robust += w * a.g, h_robust += w * a.h;
  }
  std::printf("  along, as the solver weighs blocks (Huber, outliers above %.2f sigma rms dropped): implied shift %.2f cm\n",
              limit, -100 * g_robust / h_robust);
  std::printf("%-22s %6s | %s\n", "kind", "blocks", "g per cm, h per cm^2: along | side | up");
  for (const auto& [kind, e] : by_kind) {
    std::printf("%-22s %6d | %8.1f %7.2f | %8.1f %7.2f | %8.1f %7.2f\n", kind.c_str(), e.blocks, e.g[0] * 0.01, e.h[0] * 1e-4,
                e.g[1] * 0.01, e.h[1] * 1e-4, e.g[2] * 0.01, e.h[2] * 1e-4);
  }
  std::sort(pushes.begin(), pushes.end(), [](const Push& a, const Push& b) { return std::abs(a.g) > std::abs(b.g); });
  std::printf("hardest pushes along the drive (g > 0: towards moving all cameras back):\n");
  for (size_t i = 0; i < std::min<size_t>(15, pushes.size()); ++i) std::printf("  %s\n", pushes[i].what.c_str());
  return 0;
}

}  // namespace
}  // namespace lvba

int main(int argc, char** argv) { return lvba::Main(argc, argv); }
