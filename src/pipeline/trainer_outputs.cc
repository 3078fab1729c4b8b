#include "pipeline/trainer_outputs.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "dataset/frame_cache.h"
#include "evaluation/eval_dump.h"
#include "image/image_io.h"
#include "image/undistort.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/nearest_in_time.h"
#include "util/progress.h"
#include "util/parallel_for.h"

namespace lvba {

namespace fs = std::filesystem;

std::string TrainerOutputOptions::Check() const {
  if (depth_window < 0) return "output.depth_window must be >= 0";
  if (init_points < 0) return "output.init_points must be >= 0";
  return "";
}

namespace {

// Each channel divided by `divide_by`, rounded and clamped.
void DivideBy(double divide_by, ImageRgb8* image) {
  for (uint8_t& v : image->data) v = ToByte(v / divide_by);
}

void WriteImages(const Dataset& d, const Reconstruction& model, const TrainerOutputOptions& o, const std::string& dir) {
  const double eps0 = model.GetImage(1).exposure;
  bool distorted = false;
  for (const RigCamera& c : d.rig.cameras) distorted = distorted || HasDistortion(c.camera);
  const bool link = !distorted && !o.normalize_exposure;
  Progress progress(link ? "outputs: link images" : "outputs: undistort images", d.camera_frames.size());
  fs::create_directories(fs::path(dir) / "images");
  ParallelFor(static_cast<long>(d.camera_frames.size()), [&](long i) {
    const Image& image = model.GetImage(static_cast<image_t>(i + 1));
    const fs::path out = fs::path(dir) / "images" / image.name;
    if (!fs::is_directory(out.parent_path())) {
#pragma omp critical(trainer_output_dirs)
      fs::create_directories(out.parent_path());
    }
    if (link) {
      fs::create_symlink(fs::absolute(d.camera_frames[i].image_path), out);
    } else {
      ImageRgb8 pixels = *ReadCameraImage(d, i);
      const Camera& source = d.CameraOf(i).camera;
      if (HasDistortion(source)) pixels = UndistortImage(pixels, source, model.GetCamera(image.camera_id));
      if (o.normalize_exposure) DivideBy(image.exposure / eps0, &pixels);
      WriteImageFile(out.string(), pixels);
    }
    progress.Tick();
  });
}

std::string DepthName(const std::string& image_name) {
  return fs::path(image_name).replace_extension(".png").generic_string();
}

void WriteDepths(const Dataset& d, const Reconstruction& model, const std::vector<Rigid3d>& world_from_lidar,
                 int window, const std::string& dir) {
  const long scans = static_cast<long>(d.lidar_frames.size());
  Progress progress("outputs: depth images", d.camera_frames.size());
  fs::create_directories(fs::path(dir) / "depths");
  ParallelFor(static_cast<long>(d.camera_frames.size()), [&](long i) {
    const Image& image = model.GetImage(static_cast<image_t>(i + 1));
    const Camera& camera = model.GetCamera(image.camera_id);
    const int w = static_cast<int>(camera.width), h = static_cast<int>(camera.height);
    std::vector<float> depth(size_t(w) * h, std::numeric_limits<float>::infinity());
    if (scans > 0) {
      const long nearest = static_cast<long>(NearestInTime(d.lidar_frames, d.camera_frames[i].timestamp,
                                                           [](const LidarFrame& f) { return f.timestamp; }));
      for (long s = std::max(0l, nearest - window); s <= std::min(scans - 1, nearest + window); ++s) {
        const Rigid3d cam_from_lidar = image.cam_from_world * world_from_lidar[s];
        const std::shared_ptr<const ScanReadResult> scan = ReadLidarScan(d, s);
        for (const LidarPoint& p : scan->points) {
          const Eigen::Vector3d pc = cam_from_lidar * p.Position();
          if (pc.z() < 0.1) continue;
          const Eigen::Vector2d px = camera.ImgFromCam(pc);
          if (!(px.x() >= 0 && px.y() >= 0 && px.x() < w && px.y() < h)) continue;
          float& z = depth[size_t(px.y()) * w + size_t(px.x())];
          z = std::min(z, static_cast<float>(pc.z()));
        }
      }
    }
    std::vector<uint16_t> millimetres(depth.size(), 0);
    for (size_t k = 0; k < depth.size(); ++k) {
      const double mm = std::round(double(depth[k]) * 1000.0);
      if (std::isfinite(mm) && mm < 65536.0) millimetres[k] = static_cast<uint16_t>(mm);  // else 0: none
    }
    const fs::path out = fs::path(dir) / "depths" / DepthName(image.name);
    if (!fs::is_directory(out.parent_path())) {
#pragma omp critical(trainer_output_dirs)
      fs::create_directories(out.parent_path());
    }
    WriteDepthPng16(out.string(), w, h, millimetres);
    progress.Tick();
  });
}

// Every k-th voxel of the map, so that about `points` remain.
RadianceMap Thinned(const RadianceMap& map, size_t points) {
  const size_t stride = std::max<size_t>(1, (map.Size() + points - 1) / std::max<size_t>(points, 1));
  RadianceMap thinned;
  for (size_t i = 0; i < map.Size(); i += stride) {
    thinned.xyz.push_back(map.xyz[i]);
    thinned.radiance.push_back(map.radiance[i]);
  }
  return thinned;
}

void WriteTransformsJson(const std::string& path, const Reconstruction& model, bool depths, bool ply) {
  // Nerfstudio's intrinsics, shared at the top for one camera, per frame for a rig of several.
  auto intrinsics = [](const Camera& camera) {
    const Eigen::Matrix3d k = camera.CalibrationMatrix();
    return nlohmann::json{{"w", camera.width}, {"h", camera.height}, {"fl_x", k(0, 0)}, {"fl_y", k(1, 1)},
                          {"cx", k(0, 2)}, {"cy", k(1, 2)}, {"k1", 0.0}, {"k2", 0.0}, {"p1", 0.0}, {"p2", 0.0}};
  };
  const bool per_frame = model.Cameras().size() > 1;
  nlohmann::json j = per_frame ? nlohmann::json::object() : intrinsics(model.Cameras().begin()->second);
  j["camera_model"] = "OPENCV";
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& [id, image] : model.Images()) {
    Eigen::Matrix4d c2w = image.cam_from_world.Inverse().ToMatrix4d();
    c2w.block<3, 2>(0, 1) *= -1;  // OpenCV camera axes (x right, y down, z forward) -> OpenGL
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 4; ++r) rows.push_back({c2w(r, 0), c2w(r, 1), c2w(r, 2), c2w(r, 3)});
    nlohmann::json frame = {{"file_path", "./images/" + image.name}, {"transform_matrix", rows}, {"colmap_im_id", id}};
    if (depths) frame["depth_file_path"] = "depths/" + DepthName(image.name);
    if (per_frame) frame.update(intrinsics(model.GetCamera(image.camera_id)));
    frames.push_back(frame);
  }
  j["frames"] = frames;
  j["applied_transform"] = {{1.0, 0.0, 0.0, 0.0}, {0.0, 1.0, 0.0, 0.0}, {0.0, 0.0, 1.0, 0.0}};
  if (ply) j["ply_file_path"] = "sparse_pc.ply";
  AtomicFile file(path, false);
  file.stream() << j.dump(2) << "\n";
  file.Commit();
}

}  // namespace

void WriteTrainerOutputs(const Dataset& d, const Reconstruction& model, const std::vector<Rigid3d>& world_from_lidar,
                         const RadianceMap& map, const TrainerOutputOptions& o, const std::string& dir) {
  if (model.Images().empty()) return;
  if (o.images) WriteImages(d, model, o, dir);
  if (o.depths) WriteDepths(d, model, world_from_lidar, o.depth_window, dir);
  const bool ply = o.init_points > 0 && map.Size() > 0;
  if (ply) WriteRadianceMapPly(dir + "/sparse_pc.ply", Thinned(map, static_cast<size_t>(o.init_points)), nullptr);
  if (o.transforms_json) WriteTransformsJson(dir + "/transforms.json", model, o.depths, ply);
}

}  // namespace lvba
