#include "dataset/kitti_raw.h"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "dataset/kitti_calib.h"
#include "geometry/timed_pose.h"
#include "util/error.h"
#include "util/file_list.h"
#include "util/text_lines.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
constexpr double kEarthRadius = 6378137.0;

std::vector<double> ReadTimestamps(const std::string& path) {
  TextLineReader reader(path);
  std::vector<double> times;
  std::string line;
  while (reader.NextDataLine(&line)) {
    times.push_back(ParseKittiTimestamp(line, path + ":" + std::to_string(reader.line_number())));
    if (times.size() > 1 && !(times.back() > times[times.size() - 2])) {
      reader.Fail("timestamps must increase strictly");
    }
  }
  return times;
}


void CheckCount(const std::string& what, size_t n, const std::string& other, size_t m) {
  if (n != m) {
    throw FormatError(what + " has " + std::to_string(n) + " entries but " + other + " has " + std::to_string(m));
  }
}

}  // namespace

double ParseKittiTimestamp(const std::string& text, const std::string& where) {
  std::tm tm{};
  std::istringstream in(text);
  in >> std::get_time(&tm, "%Y-%m-%d %H:%M:%S");
  std::string fraction;
  if (in.fail() || in.get() != '.' || !(in >> fraction) || fraction.empty() ||
      fraction.find_first_not_of("0123456789") != std::string::npos) {
    throw FormatError(where + ": expected a timestamp 'YYYY-MM-DD HH:MM:SS.fffffffff', found '" + text + "'");
  }
  const double seconds = static_cast<double>(timegm(&tm));
  return seconds + std::stod("0." + fraction);
}

Rigid3d OxtsToWorldFromImu(double lat, double lon, double alt, double roll, double pitch, double yaw,
                           double mercator_scale) {
  const double tx = mercator_scale * lon * M_PI * kEarthRadius / 180.0;
  const double ty = mercator_scale * kEarthRadius * std::log(std::tan((90.0 + lat) * M_PI / 360.0));
  const Eigen::Quaterniond rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  return Rigid3d(rotation, Eigen::Vector3d(tx, ty, alt));
}

Dataset ReadKittiRaw(const std::string& drive_dir_in, const std::vector<int>& cameras) {
  const std::string drive_dir = fs::path(drive_dir_in).lexically_normal().string();
  const std::string calib_dir = fs::path(drive_dir).parent_path().string();
  Dataset dataset;
  dataset.root = drive_dir;
  dataset.format = "kitti_raw";

  const KittiCalibFile cam_to_cam(calib_dir + "/calib_cam_to_cam.txt");
  const KittiCalibFile velo_to_cam(calib_dir + "/calib_velo_to_cam.txt");
  const KittiCalibFile imu_to_velo(calib_dir + "/calib_imu_to_velo.txt");
  for (const char* name : {"/calib_cam_to_cam.txt", "/calib_velo_to_cam.txt", "/calib_imu_to_velo.txt"}) {
    dataset.outside_files.push_back(calib_dir + name);
  }
  if (cameras.empty()) throw OptionError("--cameras: name at least one of KITTI's cameras 0-3");
  const std::vector<double> r_rect = cam_to_cam.Get("R_rect_00", 9);
  Eigen::Matrix4d rect = Eigen::Matrix4d::Identity();
  rect.topLeftCorner<3, 3>() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r_rect.data());
  dataset.rig.cameras.clear();
  for (int index : cameras) {
    if (index < 0 || index > 3) throw OptionError("--cameras: KITTI's cameras are 0-3, not " + std::to_string(index));
    char id[3];
    std::snprintf(id, sizeof(id), "%02d", index);
    const RectifiedProjection p = SplitProjection(cam_to_cam.Get(std::string("P_rect_") + id, 12));
    const std::vector<double> size = cam_to_cam.Get(std::string("S_rect_") + id, 2);
    RigCamera c;
    c.name = std::string("image_") + id;
    c.camera.camera_id = static_cast<camera_t>(dataset.rig.cameras.size() + 1);
    c.camera.model_id = CameraModelId::kPinhole;
    c.camera.width = static_cast<uint64_t>(size[0]);
    c.camera.height = static_cast<uint64_t>(size[1]);
    c.camera.params = {p.fx, p.fy, p.cx, p.cy};
    // camN (rectified) <- cam0 (rectified) <- cam0 (unrectified) <- velodyne.
    const Rigid3d cam_from_cam0rect(Eigen::Quaterniond::Identity(), p.offset_from_cam0);
    c.lidar_from_cam = (cam_from_cam0rect * Rigid3d::FromMatrix4d(rect) * velo_to_cam.RigidFromRT("R", "T")).Inverse();
    for (const RigCamera& other : dataset.rig.cameras) {
      if (other.name == c.name) throw OptionError("--cameras: camera " + std::to_string(index) + " named twice");
    }
    dataset.rig.cameras.push_back(c);
  }
  const Rigid3d imu_from_velo = imu_to_velo.RigidFromRT("R", "T").Inverse();

  // OXTS poses, re-anchored so the first IMU pose is the world origin.
  const std::vector<double> oxts_times = ReadTimestamps(drive_dir + "/oxts/timestamps.txt");
  const std::vector<std::string> oxts_files = SortedFilesWithExtension(drive_dir + "/oxts/data", ".txt");
  CheckCount(drive_dir + "/oxts/timestamps.txt", oxts_times.size(), drive_dir + "/oxts/data", oxts_files.size());
  std::vector<TimedPose> world_from_imu;
  double scale = 0;
  Rigid3d first_from_world;
  for (size_t i = 0; i < oxts_files.size(); ++i) {
    TextLineReader reader(oxts_files[i]);
    std::string line;
    if (!reader.NextDataLine(&line)) reader.Fail("empty OXTS file");
    const std::vector<std::string> f = SplitFields(line);
    if (f.size() != 30) reader.Fail("expected 30 OXTS values, found " + std::to_string(f.size()));
    double v[6];
    for (int k = 0; k < 6; ++k) {
      if (!ParseDouble(f[k], &v[k])) reader.Fail("OXTS value " + std::to_string(k + 1) + " is not a number");
    }
    if (i == 0) scale = std::cos(v[0] * M_PI / 180.0);
    const Rigid3d pose = OxtsToWorldFromImu(v[0], v[1], v[2], v[3], v[4], v[5], scale);
    if (i == 0) first_from_world = pose.Inverse();
    world_from_imu.push_back({oxts_times[i], first_from_world * pose});
  }
  if (world_from_imu.empty()) throw FormatError(drive_dir + "/oxts/data: no OXTS files");

  const std::vector<double> scan_times = ReadTimestamps(drive_dir + "/velodyne_points/timestamps.txt");
  const std::vector<std::string> scans = SortedFilesWithExtension(drive_dir + "/velodyne_points/data", ".bin");
  CheckCount(drive_dir + "/velodyne_points/timestamps.txt", scan_times.size(), drive_dir + "/velodyne_points/data", scans.size());
  // KITTI's scans are not motion-compensated: each carries its sweep's motion from the OXTS
  // trajectory (start and end times from timestamps_start/_end.txt), applied when it is read.
  const std::string start_path = drive_dir + "/velodyne_points/timestamps_start.txt";
  const std::string end_path = drive_dir + "/velodyne_points/timestamps_end.txt";
  const bool has_sweeps = fs::exists(start_path) && fs::exists(end_path);
  std::vector<double> sweep_start, sweep_end;
  if (has_sweeps) {
    sweep_start = ReadTimestamps(start_path);
    sweep_end = ReadTimestamps(end_path);
    CheckCount(start_path, sweep_start.size(), drive_dir + "/velodyne_points/data", scans.size());
    CheckCount(end_path, sweep_end.size(), drive_dir + "/velodyne_points/data", scans.size());
  } else {
    dataset.warnings.push_back(drive_dir + "/velodyne_points: no timestamps_start/_end.txt, scans used without motion compensation");
  }
  for (size_t i = 0; i < scans.size(); ++i) {
    if (fs::file_size(scans[i]) == 0) {
      dataset.warnings.push_back(scans[i] + ": empty scan, LiDAR frame skipped");
      continue;
    }
    LidarFrame frame{scan_times[i], InterpolatePose(world_from_imu, scan_times[i]) * imu_from_velo, scans[i], true, {}};
    if (has_sweeps && sweep_end[i] > sweep_start[i] && scan_times[i] >= sweep_start[i] && scan_times[i] <= sweep_end[i]) {
      const Rigid3d ref_from_world = frame.world_from_lidar.Inverse();
      SweepMotion motion;
      motion.ref_from_start = ref_from_world * InterpolatePose(world_from_imu, sweep_start[i]) * imu_from_velo;
      motion.ref_from_end = ref_from_world * InterpolatePose(world_from_imu, sweep_end[i]) * imu_from_velo;
      motion.reference_fraction = (scan_times[i] - sweep_start[i]) / (sweep_end[i] - sweep_start[i]);
      frame.sweep = motion;
    }
    dataset.lidar_frames.push_back(frame);
  }

  const bool prefix = dataset.rig.cameras.size() > 1;  // unique names relative to the drive folder
  for (uint32_t k = 0; k < dataset.rig.cameras.size(); ++k) {
    const RigCamera& c = dataset.rig.cameras[k];
    const std::string folder = drive_dir + "/" + c.name;
    const std::vector<double> image_times = ReadTimestamps(folder + "/timestamps.txt");
    const std::vector<std::string> images = SortedFilesWithExtension(folder + "/data", ".png");
    CheckCount(folder + "/timestamps.txt", image_times.size(), folder + "/data", images.size());
    for (size_t i = 0; i < images.size(); ++i) {
      CameraFrame frame;
      frame.timestamp = image_times[i];
      frame.name = (prefix ? c.name + "/" : std::string()) + fs::path(images[i]).filename().string();
      frame.image_path = images[i];
      frame.world_from_cam = InterpolatePose(world_from_imu, image_times[i]) * imu_from_velo * c.lidar_from_cam;
      frame.camera = k;
      dataset.camera_frames.push_back(frame);
    }
  }
  SortImagesAndNumberShots(&dataset);
  return dataset;
}

}  // namespace lvba
