#include "pipeline/run_outputs.h"

#include <filesystem>

#include "colmap_io/database.h"
#include "colmap_io/model_io.h"
#include "colmap_io/project_ini.h"
#include "colmap_io/two_view_geometry.h"
#include "dataset/frame_cache.h"
#include "geometry/timed_pose.h"
#include "image/undistort.h"
#include "pipeline/map_output.h"
#include "pipeline/trainer_outputs.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/parallel_for.h"

namespace lvba {

namespace fs = std::filesystem;

namespace {

// RGB of every point3D: the mean over its observations of I / eps (bilinear at the observation),
// times frame 0's exposure. Per image in parallel, summed in image order (deterministic).
void ColourPoints3D(const Dataset& d, const std::vector<double>& exposures, Reconstruction* model) {
  const size_t n = d.camera_frames.size();
  std::vector<std::vector<std::pair<point3D_t, Eigen::Vector3f>>> seen(n);
  ParallelFor(static_cast<long>(n), [&](long i) {
    const Image& image = model->GetImage(static_cast<image_t>(i + 1));
    if (image.points2D.empty()) return;
    const std::shared_ptr<const ImageRgb8> rgb_image = ReadCameraImage(d, i);
    const ImageRgb8& rgb = *rgb_image;
    for (const Point2D& point : image.points2D) {
      Eigen::Vector3f c;
      if (point.HasPoint3D() && SampleBilinear(rgb, point.xy.x(), point.xy.y(), &c)) {
        seen[i].emplace_back(point.point3D_id, c / static_cast<float>(exposures[i]));
      }
    }
  });
  std::map<point3D_t, std::pair<Eigen::Vector3f, int>> sums;
  for (const auto& image : seen) {
    for (const auto& [pid, c] : image) {
      auto& [sum, count] = sums.try_emplace(pid, Eigen::Vector3f::Zero(), 0).first->second;
      sum += c, ++count;
    }
  }
  const float scale = n > 0 ? static_cast<float>(exposures[0]) : 1.0f;
  for (const auto& [pid, sum_count] : sums) {
    const Eigen::Vector3f c = scale * sum_count.first / float(sum_count.second);
    model->GetPoint3D(pid).color = {ToByte(c[0]), ToByte(c[1]), ToByte(c[2])};
  }
}

}  // namespace

Reconstruction BuildExportModel(const RunProducts& p) {
  const Dataset& d = *p.dataset;
  Reconstruction model;
  // One model camera per rig camera (id = index + 1). Trainers read images/ as PINHOLE cameras
  // (trainer_outputs.h): the model then describes those images, its 2D points carried through the
  // undistortion too (below, after the colours are taken from the source images at the distorted
  // coordinates).
  const bool undistort_any = p.trainer.images;
  for (const RigCamera& rig_camera : d.rig.cameras) {
    const Camera& camera = rig_camera.camera;
    model.AddCamera(undistort_any && !IsPinhole(camera) ? PinholeOf(camera) : camera);
  }
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    Image image;
    image.image_id = static_cast<image_t>(i + 1);
    image.name = d.camera_frames[i].name;
    image.camera_id = d.CameraOf(i).camera.camera_id;
    image.cam_from_world = p.world_from_cam[i].Inverse();
    image.exposure = p.exposures[i];
    if (p.scene != nullptr && p.scene->ExistsImage(static_cast<image_t>(i))) {
      for (const Point2D& point : p.scene->GetImage(static_cast<image_t>(i)).points2D) {
        Point2D unlinked;
        unlinked.xy = point.xy;
        image.points2D.push_back(unlinked);
      }
    }
    model.AddImage(image);
  }
  if (p.scene != nullptr) {
    for (const auto& [id, point] : p.scene->Points3D()) {
      Point3D exported = point;
      for (TrackElement& el : exported.track) el.image_id += 1;
      model.AddPoint3D(exported);
    }
    if (p.colour_points3D) ColourPoints3D(d, p.exposures, &model);
  }
  for (const auto& [id, image] : model.Images()) {
    const Camera& source = d.CameraOf(id - 1).camera;
    const Camera& target = model.GetCamera(image.camera_id);
    if (target.model_id == source.model_id) continue;
    for (Point2D& point : model.GetImage(id).points2D) point.xy = target.ImgFromCam(source.CamFromImg(point.xy));
  }
  return model;
}

namespace {

// The folder the image names are relative to (COLMAP's image_path), or "" when there is none:
// KITTI's rig images lie in image_0N/data/ but are named image_0N/FILE.
std::string ImageRoot(const Dataset& d) {
  if (d.camera_frames.empty()) return "";
  std::string root;
  for (const CameraFrame& f : d.camera_frames) {
    const std::string& path = f.image_path;
    const std::string& name = f.name;
    if (path.size() <= name.size() || path.compare(path.size() - name.size(), name.size(), name) != 0) return "";
    const std::string here = fs::absolute(path.substr(0, path.size() - name.size())).lexically_normal().string();
    if (root.empty()) root = here;
    if (here != root) return "";
  }
  return root;
}

// OUT/images/NAME linked to each image: the image root of a dataset whose names do not follow its
// folders.
void LinkImagesByName(const Dataset& d, const std::string& dir) {
  for (const CameraFrame& f : d.camera_frames) {
    const fs::path link = fs::path(dir) / "images" / f.name;
    fs::create_directories(link.parent_path());
    std::error_code ec;
    fs::create_symlink(fs::absolute(f.image_path), link, ec);
    if (ec) throw IoError(link.string() + ": cannot link to " + f.image_path + " (" + ec.message() + ")");
  }
}

size_t WriteSeedDatabase(const std::string& path, const Reconstruction& model, const Dataset& d) {
  Database db = Database::Create(path);
  db.BeginTransaction();
  for (const auto& [id, camera] : model.Cameras()) db.WriteCamera(camera);
  for (const auto& [id, image] : model.Images()) {
    const Rigid3d input_cam_from_world = d.camera_frames[id - 1].world_from_cam.Inverse();
    db.WriteImage({id, image.name, image.camera_id, input_cam_from_world.rotation, input_cam_from_world.OriginInSource()});
    std::vector<Keypoint> keypoints;
    for (const Point2D& point : image.points2D) {
      Keypoint kp;
      kp.x = static_cast<float>(point.xy.x());
      kp.y = static_cast<float>(point.xy.y());
      keypoints.push_back(kp);
    }
    db.WriteKeypoints(id, keypoints);
  }
  // Reference frame (track[0]) to each target: the correspondences the photometric cost used.
  std::map<std::pair<image_t, image_t>, FeatureMatches> pairs;
  for (const auto& [pid, point] : model.Points3D()) {
    const TrackElement& ref = point.track.front();
    for (size_t k = 1; k < point.track.size(); ++k) {
      const TrackElement& target = point.track[k];
      if (target.image_id == ref.image_id) continue;
      if (ref.image_id < target.image_id) {
        pairs[{ref.image_id, target.image_id}].push_back({ref.point2D_idx, target.point2D_idx});
      } else {
        pairs[{target.image_id, ref.image_id}].push_back({target.point2D_idx, ref.point2D_idx});
      }
    }
  }
  for (const auto& [ids, matches] : pairs) {
    db.WriteMatches(ids.first, ids.second, matches);
    const Image& first = model.GetImage(ids.first);
    const Image& second = model.GetImage(ids.second);
    db.WriteTwoViewGeometry(ids.first, ids.second,
                            CalibratedTwoViewGeometry(model.GetCamera(first.camera_id), first.cam_from_world,
                                                      model.GetCamera(second.camera_id), second.cam_from_world, matches));
  }
  db.EndTransaction();
  db.Close();
  return pairs.size();
}

}  // namespace

void WritePoseFiles(const std::string& dir, const Dataset& d, const std::vector<Rigid3d>& world_from_lidar,
                    const std::vector<Rigid3d>& world_from_cam) {
  std::vector<TimedPose> lidar;
  std::vector<std::vector<TimedPose>> cams(d.rig.cameras.size());  // TUM files cannot mix cameras
  for (size_t j = 0; j < d.lidar_frames.size(); ++j) lidar.push_back({d.lidar_frames[j].timestamp, world_from_lidar[j]});
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    cams[d.camera_frames[i].camera].push_back({d.camera_frames[i].timestamp + d.CameraOf(i).time_offset, world_from_cam[i]});
  }
  fs::create_directories(dir + "/poses");
  WriteTumFile(dir + "/poses/lidar_poses.txt", lidar);
  // The first camera's file keeps its one-camera name; the others are named after their camera.
  for (size_t k = 0; k < cams.size(); ++k) {
    WriteTumFile(dir + (k == 0 ? std::string("/poses/camera_poses.txt") : "/poses/camera_poses_" + d.rig.cameras[k].name + ".txt"),
                 cams[k]);
  }
}

ExportCounts WriteRunOutputs(const RunProducts& p, const std::string& dir, const std::string& final_dir) {
  const Dataset& d = *p.dataset;
  ExportCounts counts;
  const Reconstruction model = BuildExportModel(p);
  const std::string problem = model.Validate();
  if (!problem.empty()) throw Error("internal: exported model is inconsistent: " + problem);
  WriteModel(dir + "/sparse/0", model, ModelFormat::kBoth);
  counts.images = model.Images().size();
  counts.points3D = model.Points3D().size();
  counts.observations = model.NumObservations();
  counts.matched_pairs = WriteSeedDatabase(dir + "/database.db", model, d);
  const std::string final_abs = fs::absolute(final_dir).lexically_normal().string();
  std::string image_root = p.trainer.images ? final_abs + "/images" : ImageRoot(d);
  if (image_root.empty()) {
    LinkImagesByName(d, dir);
    image_root = final_abs + "/images";
  }
  WriteProjectIni(dir + "/project.ini", {final_abs + "/database.db", image_root, final_abs + "/sparse/0"});
  WritePoseFiles(dir, d, p.world_from_lidar, p.world_from_cam);
  WriteExposuresFile(dir + "/exposures.txt", model);
  const RunMap map = WriteRunMap(p, dir);
  WriteTrainerOutputs(d, model, p.world_from_lidar, *map.for_trainers, p.trainer, dir);
  counts.map_points = map.points;
  return counts;
}

}  // namespace lvba
