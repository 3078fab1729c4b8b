#include "dataset/kitti_odometry.h"

#include <filesystem>

#include "dataset/kitti_calib.h"
#include "geometry/timed_pose.h"
#include "util/error.h"
#include "util/file_list.h"
#include "util/text_lines.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;


std::vector<Rigid3d> ReadKittiPoses(const std::string& path) {
  TextLineReader reader(path);
  std::vector<Rigid3d> poses;
  std::string line;
  while (reader.NextDataLine(&line)) {
    const std::vector<std::string> f = SplitFields(line);
    if (f.size() != 12) reader.Fail("expected 12 numbers (3x4 row-major), found " + std::to_string(f.size()));
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    for (int k = 0; k < 12; ++k) {
      if (!ParseDouble(f[k], &m(k / 4, k % 4))) reader.Fail("value " + std::to_string(k + 1) + " is not a number");
    }
    poses.push_back(Rigid3d::FromMatrix4d(m));
  }
  return poses;
}

}  // namespace

Dataset ReadKittiOdometry(const std::string& sequence_dir_in, const std::string& initial_lidar_poses) {
  const fs::path sequence_dir = fs::path(sequence_dir_in).lexically_normal();
  Dataset dataset;
  dataset.root = sequence_dir.string();
  dataset.format = "kitti_odometry";
  const KittiCalibFile calib(sequence_dir.string() + "/calib.txt");
  const RectifiedProjection p2 = SplitProjection(calib.Get("P2", 12));
  const Rigid3d cam0_from_velo = calib.RigidFrom3x4("Tr");
  const Rigid3d cam2_from_cam0(Eigen::Quaterniond::Identity(), p2.offset_from_cam0);
  dataset.rig.cameras[0].lidar_from_cam = (cam2_from_cam0 * cam0_from_velo).Inverse();

  const std::vector<std::string> images = SortedFilesWithExtension(sequence_dir.string() + "/image_2", ".png");
  const std::vector<std::string> scans = SortedFilesWithExtension(sequence_dir.string() + "/velodyne", ".bin");
  std::vector<double> times;
  {
    const std::string path = sequence_dir.string() + "/times.txt";
    TextLineReader reader(path);
    std::string line;
    while (reader.NextDataLine(&line)) {
      double t;
      if (!ParseDouble(line, &t)) reader.Fail("expected one time in seconds");
      if (!times.empty() && !(t > times.back())) reader.Fail("times must increase strictly");
      times.push_back(t);
    }
  }
  if (images.size() != times.size() || scans.size() != times.size()) {
    throw FormatError(sequence_dir.string() + ": times.txt has " + std::to_string(times.size()) + " entries, image_2 " +
                      std::to_string(images.size()) + " images and velodyne " + std::to_string(scans.size()) + " scans");
  }
  if (times.empty()) throw FormatError(sequence_dir.string() + ": empty sequence");
  Camera& camera = dataset.rig.cameras[0].camera;
  camera.camera_id = 1;
  camera.model_id = CameraModelId::kPinhole;
  camera.params = {p2.fx, p2.fy, p2.cx, p2.cy};
  // Odometry calib has no image size; KITTI sequences are 1241x376 or 1226x370 (sequence-dependent),
  // so the size comes from the first image's PNG header.
  {
    std::ifstream png(images.front(), std::ios::binary);
    unsigned char header[24] = {};
    png.read(reinterpret_cast<char*>(header), 24);
    if (!png || header[1] != 'P' || header[2] != 'N' || header[3] != 'G') {
      throw FormatError(images.front() + ": not a PNG image");
    }
    camera.width = (uint64_t(header[16]) << 24) | (header[17] << 16) | (header[18] << 8) | header[19];
    camera.height = (uint64_t(header[20]) << 24) | (header[21] << 16) | (header[22] << 8) | header[23];
  }

  const fs::path gt_path = sequence_dir.parent_path().parent_path() / "poses" / (sequence_dir.filename().string() + ".txt");
  std::vector<Rigid3d> gt_world_from_lidar;
  if (fs::exists(gt_path)) {
    const std::vector<Rigid3d> world_from_cam0 = ReadKittiPoses(gt_path.string());
    if (world_from_cam0.size() != times.size()) {
      throw FormatError(gt_path.string() + ": has " + std::to_string(world_from_cam0.size()) + " poses but times.txt has " +
                        std::to_string(times.size()));
    }
    GroundTruth gt;
    for (const Rigid3d& p : world_from_cam0) {
      gt.world_from_lidar.push_back(p * cam0_from_velo);
      gt.world_from_cam.push_back(gt.world_from_lidar.back() * dataset.rig.cameras[0].lidar_from_cam);
    }
    gt_world_from_lidar = gt.world_from_lidar;
    dataset.ground_truth = gt;
  }
  std::vector<Rigid3d> initial = gt_world_from_lidar;
  if (!initial_lidar_poses.empty()) {
    const std::vector<TimedPose> poses = ReadTumFile(initial_lidar_poses);
    if (poses.size() != times.size()) {
      throw FormatError(initial_lidar_poses + ": has " + std::to_string(poses.size()) + " poses but the sequence has " +
                        std::to_string(times.size()) + " scans");
    }
    initial.clear();
    for (const TimedPose& p : poses) initial.push_back(p.world_from_sensor);
  }
  if (initial.empty()) {
    throw FormatError(sequence_dir.string() + ": no poses: neither " + gt_path.string() + " nor --initial-poses");
  }
  for (size_t i = 0; i < times.size(); ++i) {
    dataset.lidar_frames.push_back({times[i], initial[i], scans[i], true});
    CameraFrame frame;
    frame.timestamp = times[i];
    frame.name = fs::path(images[i]).filename().string();
    frame.image_path = images[i];
    frame.world_from_cam = initial[i] * dataset.rig.cameras[0].lidar_from_cam;
    dataset.camera_frames.push_back(frame);
  }
  return dataset;
}

}  // namespace lvba
