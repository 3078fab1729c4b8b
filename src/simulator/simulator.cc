#include "simulator/simulator.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "dataset/folder_format.h"
#include "geometry/pose_noise.h"
#include "image/image_io.h"
#include "lidar/scan_io.h"
#include "simulator/lidar_model.h"
#include "simulator/world_builder.h"
#include "util/atomic_directory.h"
#include "util/error.h"
#include "util/progress.h"
#include "util/parallel_for.h"

namespace lvba {
namespace {

// Counter-based noise: the value for (seed, stream, index) does not depend on evaluation order,
// so results are identical for any thread count.
uint64_t Mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
double Gaussian(uint64_t seed, uint64_t stream, uint64_t index) {
  const uint64_t a = Mix64(seed * 0x100000001b3ull ^ Mix64(stream * 0x9e37ull ^ Mix64(index)));
  const uint64_t b = Mix64(a);
  const double u1 = ((a >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  const double u2 = (b >> 11) * (1.0 / 9007199254740992.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * M_PI * u2);
}

struct SimulatedCamera {
  std::string name;  // empty for the one camera of a mono rig
  Rigid3d front_from_cam;
};

// The rig's cameras relative to the front camera (camera axes: x right, y down, z forward).
std::vector<SimulatedCamera> RigLayout(const std::string& cameras) {
  if (cameras == "stereo") return {{"left", Rigid3d()}, {"right", Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.5, 0, 0))}};
  if (cameras == "surround") {
    const double turn = 50.0 * M_PI / 180.0;  // about the camera's down axis: + turns right
    return {{"front", Rigid3d()},
            {"left", Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(-turn, Eigen::Vector3d::UnitY())), Eigen::Vector3d(-0.2, 0, -0.1))},
            {"right", Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitY())), Eigen::Vector3d(0.2, 0, -0.1))}};
  }
  return {{"", Rigid3d()}};
}

Rigid3d NominalLidarFromCam(const std::string& trajectory) {
  Eigen::Matrix3d axes;  // columns: camera x (right), y (down), z (forward) in the LiDAR frame
  axes << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const double tilt = (trajectory == "street" ? 4.0 : 0.0) * M_PI / 180.0;  // look a bit down the road
  const Eigen::Quaterniond rotation(axes * Eigen::AngleAxisd(-tilt, Eigen::Vector3d::UnitX()).toRotationMatrix());
  return Rigid3d(rotation, Eigen::Vector3d(0.12, 0.0, -0.10));
}

ImageRgb8 Render(const Scene& scene, const Camera& camera, const Rigid3d& world_from_cam, double exposure,
                 double noise_sigma, uint64_t seed, int frame) {
  ImageRgb8 image(static_cast<int>(camera.width), static_cast<int>(camera.height));
  const Eigen::Vector3d origin = world_from_cam.translation;
  const Eigen::Matrix3d rotation = world_from_cam.rotation.toRotationMatrix();
  const double offsets[4] = {0.125, 0.375, 0.625, 0.875};
  ParallelFor(image.height, [&](int y) {
    for (int x = 0; x < image.width; ++x) {
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      for (double oy : offsets) {
        for (double ox : offsets) {
          const Eigen::Vector3d ray = rotation * camera.CamFromImg(Eigen::Vector2d(x + ox, y + oy)).normalized();
          RayHit hit;
          sum += scene.Intersect(origin, ray, 1e4, &hit) ? hit.radiance : scene.Sky(ray);
        }
      }
      uint8_t* px = image.At(x, y);
      for (int c = 0; c < 3; ++c) {
        const uint64_t index = (uint64_t(y) * image.width + x) * 3 + c;
        const double value = exposure * sum[c] / 16.0 * 255.0 + noise_sigma * Gaussian(seed, 1000 + frame, index);
        px[c] = ToByte(value);
      }
    }
  }, 4);
  return image;
}

Scan CastScan(const Scene& scene, const std::string& model, const Rigid3d& world_from_lidar, uint64_t seed, int frame) {
  const std::vector<Eigen::Vector3d> beams = LidarBeamDirections(model, frame);
  const Eigen::Matrix3d rotation = world_from_lidar.rotation.toRotationMatrix();
  const double sigma = LidarRangeNoise(model), max_range = LidarMaxRange(model);
  std::vector<LidarPoint> hits(beams.size());
  std::vector<char> valid(beams.size(), 0);
  ParallelFor(static_cast<long>(beams.size()), [&](long i) {
    RayHit hit;
    if (!scene.Intersect(world_from_lidar.translation, rotation * beams[i], max_range, &hit) || hit.distance < 0.5) return;
    const double range = hit.distance + sigma * Gaussian(seed, 2000 + frame, i);
    const Eigen::Vector3d p = beams[i] * range;
    const float intensity = 255.0f * (0.3f * hit.radiance[0] + 0.59f * hit.radiance[1] + 0.11f * hit.radiance[2]);
    hits[i] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), intensity};
    valid[i] = 1;
  }, 256);
  Scan scan;
  for (size_t i = 0; i < beams.size(); ++i) {
    if (valid[i]) scan.push_back(hits[i]);
  }
  return scan;
}

std::string FrameName(int i, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d%s", i, ext);
  return name;
}

}  // namespace

std::string SimulatorOptions::Check() const {
  if (frames < 2) return "--frames must be >= 2";
  if (width < 16 || height < 16 || width > 8192 || height > 8192) return "--width/--height must be in [16, 8192]";
  if (trajectory != "street" && trajectory != "loop") return "--trajectory must be street or loop, not '" + trajectory + "'";
  if (!IsKnownLidarModel(lidar)) return "--lidar must be spinning32, spinning64 or livox, not '" + lidar + "'";
  for (double v : {pose_noise_m, pose_noise_deg, lidar_drift_m, lidar_drift_deg, extrinsic_error_m, extrinsic_error_deg}) {
    if (!(v >= 0)) return "noise and error sizes must be >= 0";
  }
  if (!(exposure_min > 0) || !(exposure_max >= exposure_min)) return "--exposure-range LO,HI needs 0 < LO <= HI";
  if (!(image_noise >= 0)) return "--image-noise must be >= 0";
  if (!(rate_hz > 0)) return "the frame rate must be positive";
  if (!(std::abs(time_offset) < 1.0)) return "--time-offset must be below 1 s in magnitude";
  if (cameras != "mono" && cameras != "stereo" && cameras != "surround") {
    return "--cameras must be mono, stereo or surround, not '" + cameras + "'";
  }
  return "";
}

SimulationSummary Simulate(const SimulatorOptions& options, const std::string& out_dir, bool overwrite) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw OptionError(problem);
  namespace fs = std::filesystem;
  AtomicDirectory out(out_dir, {"simulate", overwrite, {}});
  const std::string root = out.path();
  fs::create_directories(root + "/lidar/scans");
  fs::create_directories(root + "/camera/images");

  const double dt = 1.0 / options.rate_hz;
  const double duration = options.frames * dt;
  const Trajectory trajectory(options.trajectory, duration, options.seed);
  const Scene scene = BuildScene(options.trajectory, duration, options.seed);
  std::mt19937 rng(options.seed);

  Dataset dataset;
  dataset.format = "folder";
  Camera camera;
  camera.model_id = CameraModelId::kPinhole;
  camera.width = options.width;
  camera.height = options.height;
  const double focal = 0.75 * options.width;
  camera.params = {focal, focal, 0.5 * options.width, 0.5 * options.height};
  const std::vector<SimulatedCamera> layout = RigLayout(options.cameras);
  std::vector<Rigid3d> lidar_from_cam_true;
  dataset.rig.cameras.clear();
  for (size_t k = 0; k < layout.size(); ++k) {
    RigCamera c;
    c.name = layout[k].name;
    c.camera = camera;
    c.camera.camera_id = static_cast<camera_t>(k + 1);
    lidar_from_cam_true.push_back(NominalLidarFromCam(options.trajectory) * layout[k].front_from_cam);
    c.lidar_from_cam = lidar_from_cam_true[k] * RandomPoseError(&rng, options.extrinsic_error_m, options.extrinsic_error_deg, false);
    dataset.rig.cameras.push_back(c);
  }
  dataset.ground_truth = GroundTruth();
  GroundTruth& gt = *dataset.ground_truth;

  // Exposure: log-space random walk per camera, clamped.
  std::vector<std::vector<double>> exposures(layout.size(), std::vector<double>(options.frames));
  std::normal_distribution<double> step(0, 0.06);
  for (std::vector<double>& camera_exposures : exposures) {
    double log_exposure = std::log(std::clamp(1.0, options.exposure_min, options.exposure_max));
    for (double& e : camera_exposures) {
      e = std::exp(log_exposure);
      log_exposure = std::clamp(log_exposure + step(rng), std::log(options.exposure_min), std::log(options.exposure_max));
    }
  }

  // The input's world correction at the current frame: input pose = drift * true pose.
  Rigid3d drift, previous_truth;
  SimulationSummary summary;
  Progress progress("simulate", options.frames);
  for (int i = 0; i < options.frames; ++i) {
    const double t_lidar = i * dt;
    const double t_cam = t_lidar + 0.2 * dt;  // the camera fires a little after the LiDAR frame starts
    const Rigid3d world_from_lidar = trajectory.WorldFromBody(t_lidar);
    if (i > 0) {
      // Odometry drift: each frame-to-frame step off by a small error in the scanner's frame, as a
      // front-end's is. Composed in the world frame instead, the error turned every later frame
      // about the world origin: 0.05 deg moved a scan 450 m out by 0.4 m per frame, and the long
      // drives' chunks past frame 700 fell apart on that (docs/long_recordings.md).
      const Rigid3d previous_input = drift * previous_truth;
      const Rigid3d input = previous_input * (previous_truth.Inverse() * world_from_lidar) *
                            RandomPoseError(&rng, options.lidar_drift_m, options.lidar_drift_deg, true);
      drift = input * world_from_lidar.Inverse();
    }
    previous_truth = world_from_lidar;

    const std::string scan_path = root + "/lidar/scans/" + FrameName(i, ".bin");
    const Scan scan = CastScan(scene, options.lidar, world_from_lidar, options.seed, i);
    WriteScanBin(scan_path, scan);
    summary.lidar_points += scan.size();
    dataset.lidar_frames.push_back({t_lidar, drift * world_from_lidar, scan_path, true});
    gt.world_from_lidar.push_back(world_from_lidar);

    for (size_t k = 0; k < layout.size(); ++k) {
      const Rigid3d world_from_cam = trajectory.WorldFromBody(t_cam) * lidar_from_cam_true[k];
      const Rigid3d pose_error = RandomPoseError(&rng, options.pose_noise_m, options.pose_noise_deg, true);
      CameraFrame frame;
      frame.timestamp = t_cam;
      frame.camera = static_cast<uint32_t>(k);
      frame.shot = static_cast<uint32_t>(i);
      frame.name = (layout[k].name.empty() ? std::string() : layout[k].name + "/") + FrameName(i, ".png");
      frame.image_path = root + "/camera/images/" + frame.name;
      frame.world_from_cam = drift * trajectory.WorldFromBody(t_cam + options.time_offset) *
                             dataset.rig.cameras[k].lidar_from_cam * pose_error;
      std::filesystem::create_directories(std::filesystem::path(frame.image_path).parent_path());
      // Image noise seeded per image; the first camera keeps the mono rig's seeds.
      const int noise_index = i + static_cast<int>(k) * 1000003;
      WriteImagePng(frame.image_path,
                    Render(scene, dataset.rig.cameras[k].camera, world_from_cam, exposures[k][i], options.image_noise, options.seed, noise_index));
      dataset.camera_frames.push_back(frame);
      gt.world_from_cam.push_back(world_from_cam);
      gt.exposures[frame.name] = exposures[k][i];
      ++summary.images;
    }
    progress.Tick();
  }
  WriteFolderDataset(root, dataset);
  out.Commit();
  return summary;
}

}  // namespace lvba
