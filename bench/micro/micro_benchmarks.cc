// Micro-benchmarks of the three hot paths (Google Benchmark; run by bench/micro.sh, never by the
// tests): the photometric residual + Jacobian per patch size, the BALM2 plane cost + Hessian per
// plane voxel (by scans in the voxel), the evaluator's splat renderer and its masked SSIM.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>

#include "evaluation/image_metrics.h"
#include "evaluation/map_renderer.h"
#include "lidar/plane_cost.h"
#include "visual/photometric_cost.h"

namespace lvba {
namespace {

Camera TestCamera(int w, int h) {
  Camera c;
  c.camera_id = 1;
  c.model_id = CameraModelId::kPinhole;
  c.width = w, c.height = h;
  c.params = {0.8 * w, 0.8 * w, 0.5 * w, 0.5 * h};
  return c;
}

// One reference patch of n x n pixels on a plane 8 m ahead, a random target image.
struct PhotometricSetup {
  Camera camera = TestCamera(640, 480);
  FloatImage target;
  ReferencePatch patch;
  double ref[7], tgt[7], eps_r = 1.0, eps_t = 1.1;
  explicit PhotometricSetup(int n) {
    target.width = 640, target.height = 480;
    target.rgb.resize(size_t(640) * 480 * 3);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(0, 255);
    for (float& v : target.rgb) v = u(rng);
    patch.point = Eigen::Vector3d(0.1, -0.2, 8.0);
    patch.normal = Eigen::Vector3d(0.1, 0.0, -1.0).normalized();
    const Eigen::Vector2d centre = camera.ImgFromCam(patch.point);
    for (int dy = -n / 2; dy <= n / 2; ++dy)
      for (int dx = -n / 2; dx <= n / 2; ++dx) {
        patch.rays.push_back(camera.CamFromImg(centre + Eigen::Vector2d(dx, dy)));
        patch.colors.push_back(Eigen::Vector3d(100, 120, 140));
      }
    PoseToBlock(Rigid3d(), ref);
    PoseToBlock(Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY())), Eigen::Vector3d(0.3, 0, 0.2)), tgt);
  }
};

// Ceres' path: residuals and the ambient Jacobian rows.
void BM_PhotometricResidualAndJacobian(benchmark::State& state) {
  PhotometricSetup s(static_cast<int>(state.range(0)));
  const PhotometricCost cost(&s.patch, &s.target, &s.camera, 0, 2.0);
  const double* params[4] = {s.ref, s.tgt, &s.eps_r, &s.eps_t};
  std::vector<double> residuals(cost.num_residuals());
  std::vector<double> j0(7 * residuals.size()), j1(7 * residuals.size()), j2(residuals.size()), j3(residuals.size());
  double* jacobians[4] = {j0.data(), j1.data(), j2.data(), j3.data()};
  for (auto _ : state) {
    cost.Evaluate(params, residuals.data(), jacobians);
    benchmark::DoNotOptimize(residuals.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["residuals"] = double(residuals.size());
}
BENCHMARK(BM_PhotometricResidualAndJacobian)->Arg(3)->Arg(5)->Arg(7)->Arg(9);

// The direct solver's linearisation of one block: its 14 x 14 normal equations.
void BM_PhotometricNormalEquations(benchmark::State& state) {
  PhotometricSetup s(static_cast<int>(state.range(0)));
  const PhotometricCost cost(&s.patch, &s.target, &s.camera, 0, 2.0);
  const double* params[4] = {s.ref, s.tgt, &s.eps_r, &s.eps_t};
  PhotometricCost::Matrix14 jtj;
  PhotometricCost::Vector14 jtr;
  double squared_norm = 0;
  for (auto _ : state) {
    cost.NormalEquations(params, &jtj, &jtr, &squared_norm);
    benchmark::DoNotOptimize(jtj.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PhotometricNormalEquations)->Arg(5)->Arg(7);

// The direct solver's trial-step cost: residuals only.
void BM_PhotometricResidualOnly(benchmark::State& state) {
  PhotometricSetup s(static_cast<int>(state.range(0)));
  const PhotometricCost cost(&s.patch, &s.target, &s.camera, 0, 2.0);
  const double* params[4] = {s.ref, s.tgt, &s.eps_r, &s.eps_t};
  std::vector<double> residuals(cost.num_residuals());
  for (auto _ : state) {
    cost.Evaluate(params, residuals.data(), nullptr);
    benchmark::DoNotOptimize(residuals.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PhotometricResidualOnly)->Arg(5)->Arg(7);

void BM_PlaneCostAndHessian(benchmark::State& state) {
  const int scans = static_cast<int>(state.range(0));
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0, 0.01);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<PointCluster> clusters(scans);
  for (PointCluster& c : clusters) {
    for (int k = 0; k < 30; ++k) c.Add(Eigen::Vector3d(u(rng), u(rng), noise(rng)));
  }
  for (auto _ : state) {
    const PlaneCostDerivatives d = PlaneCostWithDerivatives(clusters);
    // Every block the LiDAR BA adds (the upper triangle; the lower one is its transpose).
    Eigen::Matrix<double, 6, 6> sum = Eigen::Matrix<double, 6, 6>::Zero();
    for (size_t a = 0; a < clusters.size(); ++a) {
      for (size_t b = a; b < clusters.size(); ++b) sum += d.HessianBlock(a, b);
    }
    benchmark::DoNotOptimize(sum.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlaneCostAndHessian)->Arg(2)->Arg(5)->Arg(10)->Arg(20);

// range(0): map points; range(1): 0 points, 1 splat.
void BM_RenderRadianceMap(benchmark::State& state) {
  const size_t points = static_cast<size_t>(state.range(0));
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-10, 10), d(2, 40), c(0, 255);
  RadianceMap map;
  for (size_t k = 0; k < points; ++k) {
    map.xyz.push_back(Eigen::Vector3f(u(rng), u(rng) * 0.3f, d(rng)));
    map.radiance.push_back(Eigen::Vector3f(c(rng), c(rng), c(rng)));
  }
  const Camera camera = TestCamera(1242, 375);
  RenderOptions o;
  o.mode = state.range(1) == 0 ? RenderMode::kPoints : RenderMode::kSplat;
  for (auto _ : state) {
    const RenderedImage r = RenderRadianceMap(map, camera, Rigid3d(), 1.0, o);
    benchmark::DoNotOptimize(r.valid.data());
  }
  state.SetItemsProcessed(state.iterations() * points);
}
BENCHMARK(BM_RenderRadianceMap)->ArgsProduct({{100000, 600000}, {0, 1}});

// The evaluation's SSIM of one KITTI-sized image pair, the rendered map covering the lower
// range(0) percent of the rows (KITTI's renders cover the lower half to two thirds).
void BM_MaskedSsim(benchmark::State& state) {
  const int w = 1242, h = 375;
  ImageRgb8 a, b;
  a.width = b.width = w, a.height = b.height = h;
  a.data.resize(size_t(w) * h * 3), b.data.resize(a.data.size());
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> u(0, 255), noise(-20, 20);
  for (size_t k = 0; k < a.data.size(); ++k) {
    a.data[k] = static_cast<uint8_t>(u(rng));
    b.data[k] = static_cast<uint8_t>(std::clamp(a.data[k] + noise(rng), 0, 255));
  }
  std::vector<uint8_t> valid(size_t(w) * h, 0);
  const int first_row = h - h * static_cast<int>(state.range(0)) / 100;
  for (int y = first_row; y < h; ++y) {
    for (int x = 0; x < w; ++x) valid[size_t(y) * w + x] = (x * 7 + y * 3) % 5 != 0;  // holes, as points leave
  }
  for (auto _ : state) benchmark::DoNotOptimize(MaskedSsim(a, b, valid));
  state.SetItemsProcessed(state.iterations() * size_t(w) * h);
}
BENCHMARK(BM_MaskedSsim)->Arg(60)->Arg(100);

}  // namespace
}  // namespace lvba

BENCHMARK_MAIN();
