#include "dataset/fastlivo2.h"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "dataset/folder_format.h"
#include "geometry/timed_pose.h"
#include "image/image_io.h"
#include "image/undistort.h"
#include "lidar/scan_io.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/file_list.h"
#include "util/text_lines.h"

namespace lvba {

namespace fs = std::filesystem;

namespace {

// A pose's timestamp must agree with the file it belongs to when the file is named by its time.
void CheckNameTime(const std::string& file, double pose_time, const std::string& poses_path, size_t line_index) {
  double t;
  if (ParseDouble(fs::path(file).stem().string(), &t) && std::abs(t - pose_time) > 1e-3) {
    throw FormatError(poses_path + ": pose " + std::to_string(line_index + 1) + " has t=" + std::to_string(pose_time) +
                      " but its file is " + fs::path(file).filename().string());
  }
}

std::string CameraStamp(const Camera& camera) {
  std::ostringstream s;
  s << std::setprecision(17) << CameraModelName(camera.model_id) << " " << camera.width << " " << camera.height;
  for (double p : camera.params) s << " " << p;
  return s.str();
}

// Undistorts every image once; returns the undistorted paths.
std::vector<std::string> UndistortOnce(const std::string& dir, const std::vector<std::string>& images,
                                       const Camera& distorted, const Camera& pinhole) {
  const std::string out_dir = dir + "/all_image_undistorted";
  const std::string stamp_path = out_dir + "/camera.txt";
  const std::string stamp = CameraStamp(distorted);
  std::vector<std::string> out;
  for (const std::string& image : images) out.push_back(out_dir + "/" + fs::path(image).filename().string());
  bool fresh = fs::is_regular_file(stamp_path);
  if (fresh) {
    std::ifstream f(stamp_path);
    std::string line;
    std::getline(f, line);
    fresh = line == stamp;
  }
  if (fresh) {
    for (const std::string& p : out) fresh = fresh && fs::is_regular_file(p);
  }
  if (fresh) return out;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw IoError(out_dir + ": cannot create the undistorted image folder (" + ec.message() + ")");
  fs::remove(stamp_path, ec);
  for (size_t i = 0; i < images.size(); ++i) {
    const ImageRgb8 raw = ReadImageRgb8(images[i]);
    if (uint64_t(raw.width) != distorted.width || uint64_t(raw.height) != distorted.height) {
      throw FormatError(images[i] + ": image is " + std::to_string(raw.width) + "x" + std::to_string(raw.height) +
                        " but rig.yaml's camera is " + std::to_string(distorted.width) + "x" +
                        std::to_string(distorted.height));
    }
    WriteImagePng(out[i], UndistortImage(raw, distorted, pinhole));
  }
  // The stamp goes last: an interrupted pass is redone next time.
  AtomicFile file(stamp_path, false);
  file.stream() << stamp << "\n";
  file.Commit();
  return out;
}

}  // namespace

bool LooksLikeFastLivo2(const std::string& dir) {
  return fs::is_directory(dir + "/all_image") && fs::is_directory(dir + "/all_pcd_body");
}

Dataset ReadFastLivo2(const std::string& dir) {
  Dataset dataset;
  dataset.root = dir;
  dataset.format = "fastlivo2";
  dataset.rig = ReadRigYaml(dir + "/rig.yaml");
  if (dataset.rig.cameras.size() > 1) {
    throw FormatError(dir + "/rig.yaml: lists " + std::to_string(dataset.rig.cameras.size()) +
                      " cameras, but FAST-LIVO2's all_image/ holds one camera's images: give it one camera");
  }

  const std::string lidar_poses_path = dir + "/all_pcd_body/lidar_poses.txt";
  const std::vector<std::string> scans = SortedFilesWithExtension(dir + "/all_pcd_body", ".pcd");
  const std::vector<TimedPose> lidar_poses =
      ReadTumFileWithCount(lidar_poses_path, scans.size(), ".pcd scans in " + dir + "/all_pcd_body");
  CheckTimestampsIncrease(lidar_poses, lidar_poses_path);
  for (size_t i = 0; i < scans.size(); ++i) {
    CheckNameTime(scans[i], lidar_poses[i].timestamp, lidar_poses_path, i);
    if (fs::file_size(scans[i]) == 0) {
      dataset.warnings.push_back(scans[i] + ": empty scan, LiDAR frame skipped");
      continue;
    }
    dataset.lidar_frames.push_back({lidar_poses[i].timestamp, lidar_poses[i].world_from_sensor, scans[i], true});
  }

  const std::string image_poses_path = dir + "/all_image/image_poses.txt";
  std::vector<std::string> images = SortedFilesWithExtension(dir + "/all_image", ".png");
  for (const std::string& jpg : SortedFilesWithExtension(dir + "/all_image", ".jpg")) images.push_back(jpg);
  std::sort(images.begin(), images.end());
  const std::vector<TimedPose> image_poses =
      ReadTumFileWithCount(image_poses_path, images.size(), "images (.png/.jpg) in " + dir + "/all_image");
  CheckTimestampsIncrease(image_poses, image_poses_path);
  std::vector<std::string> paths = images;
  if (HasDistortion(dataset.rig.cameras[0].camera)) {
    const Camera pinhole = PinholeOf(dataset.rig.cameras[0].camera);
    paths = UndistortOnce(dir, images, dataset.rig.cameras[0].camera, pinhole);
    dataset.warnings.push_back("images undistorted from " + std::string(CameraModelName(dataset.rig.cameras[0].camera.model_id)) +
                               " into " + dir + "/all_image_undistorted");
    dataset.rig.cameras[0].camera = pinhole;
  }
  for (size_t i = 0; i < images.size(); ++i) {
    CheckNameTime(images[i], image_poses[i].timestamp, image_poses_path, i);
    CameraFrame frame;
    frame.timestamp = image_poses[i].timestamp - dataset.rig.cameras[0].time_offset;
    frame.name = fs::path(images[i]).filename().string();
    frame.image_path = paths[i];
    frame.world_from_cam = image_poses[i].world_from_sensor;
    dataset.camera_frames.push_back(frame);
  }
  return dataset;
}

}  // namespace lvba
