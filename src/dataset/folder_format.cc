#include "dataset/folder_format.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

#include "geometry/timed_pose.h"
#include "lidar/scan_io.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/file_list.h"
#include "util/nearest_name.h"
#include "util/text_lines.h"
#include "util/readable_file.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void YamlFail(const std::string& path, const YAML::Node& node, const std::string& message) {
  const long line = node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  throw FormatError(WhereInFile(path, line, message));
}

void CheckKeys(const std::string& path, const YAML::Node& map, const std::vector<std::string>& valid,
               const std::string& where) {
  for (const auto& item : map) {
    const std::string key = item.first.as<std::string>();
    if (std::find(valid.begin(), valid.end(), key) == valid.end()) {
      YamlFail(path, item.first, "unknown key '" + key + "'" + where + " (did you mean '" +
                                     NearestName(key, valid) + "'?)");
    }
  }
}

const YAML::Node Required(const std::string& path, const YAML::Node& map, const std::string& key) {
  const YAML::Node node = map[key];
  if (!node) YamlFail(path, map, "missing key '" + key + "'");
  return node;
}

template <typename T>
T As(const std::string& path, const YAML::Node& node, const std::string& what) {
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    YamlFail(path, node, what + " has the wrong type");
  }
}

std::vector<double> Numbers(const std::string& path, const YAML::Node& node, const std::string& what) {
  std::vector<double> values;
  if (!node.IsSequence()) YamlFail(path, node, what + " must be a list of numbers");
  for (const YAML::Node& item : node) {
    if (item.IsSequence()) {
      for (const YAML::Node& inner : item) values.push_back(As<double>(path, inner, what));
    } else {
      values.push_back(As<double>(path, item, what));
    }
  }
  for (double v : values) {
    if (!std::isfinite(v)) YamlFail(path, node, what + " contains a non-finite number");
  }
  return values;
}


std::vector<Rigid3d> PosesOnly(const std::vector<TimedPose>& poses) {
  std::vector<Rigid3d> out;
  for (const TimedPose& p : poses) out.push_back(p.world_from_sensor);
  return out;
}

// A link to `source` at `destination` unless they are already the same file.
void LinkInto(const std::string& source, const std::string& destination) {
  std::error_code ec;
  if (fs::exists(destination) && fs::equivalent(source, destination, ec)) return;
  fs::remove(destination, ec);
  fs::create_symlink(fs::absolute(source), destination, ec);
  if (ec) throw IoError(destination + ": cannot link to " + source + " (" + ec.message() + ")");
}

YAML::Node LoadRigYaml(const std::string& path) {
  RequireReadableFile(path, "the rig file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw FormatError(WhereInFile(path, e.mark.line + 1, "not valid YAML: " + e.msg));
  }
  if (!root.IsMap()) throw FormatError(path + ": expected a YAML map with camera, lidar_from_cam");
  return root;
}

Rigid3d RigidFromYaml(const std::string& path, const YAML::Node& root, const std::string& key) {
  const std::vector<double> m = Numbers(path, Required(path, root, key), key);
  if (m.size() != 16) {
    YamlFail(path, root[key], key + " needs 16 numbers (row-major 4x4), found " + std::to_string(m.size()));
  }
  const Eigen::Matrix4d matrix = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(m.data());
  if ((matrix.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9 ||
      (matrix.topLeftCorner<3, 3>() * matrix.topLeftCorner<3, 3>().transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3) {
    YamlFail(path, root[key], key + " is not a rigid transform (rotation not orthonormal or last row not 0 0 0 1)");
  }
  return Rigid3d::FromMatrix4d(matrix);
}

Camera CameraFromYaml(const std::string& path, const YAML::Node& camera, const std::string& where) {
  Camera c;
  const std::string model = As<std::string>(path, Required(path, camera, "model"), where + ".model");
  c.model_id = CameraModelFromName(model);
  if (c.model_id == CameraModelId::kInvalid) {
    YamlFail(path, camera["model"], "unknown camera model '" + model +
                                        "' (expected SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL or OPENCV)");
  }
  const long long width = As<long long>(path, Required(path, camera, "width"), where + ".width");
  const long long height = As<long long>(path, Required(path, camera, "height"), where + ".height");
  if (width <= 0 || height <= 0) YamlFail(path, camera, where + " width and height must be positive");
  c.width = static_cast<uint64_t>(width);
  c.height = static_cast<uint64_t>(height);
  c.params = Numbers(path, Required(path, camera, "params"), where + ".params");
  const std::string problem = c.Validate();
  if (!problem.empty()) YamlFail(path, camera, where + ": " + problem);
  return c;
}

// `camera:` + `lidar_from_cam` + `time_offset` (one camera), or `cameras:`, a list of
// {name, model, width, height, params, lidar_from_cam, time_offset}.
Rig RigFromYaml(const std::string& path, const YAML::Node& root) {
  Rig rig;
  if (root["cameras"]) {
    for (const char* single : {"camera", "lidar_from_cam", "time_offset"}) {
      if (root[single]) YamlFail(path, root[single], std::string(single) + " belongs inside each entry of cameras:");
    }
    const YAML::Node list = root["cameras"];
    if (!list.IsSequence() || list.size() == 0) YamlFail(path, list, "cameras must be a non-empty list");
    rig.cameras.clear();
    std::set<std::string> names;
    for (size_t k = 0; k < list.size(); ++k) {
      const YAML::Node item = list[k];
      const std::string where = "cameras[" + std::to_string(k) + "]";
      if (!item.IsMap()) YamlFail(path, item, where + " must be a map");
      CheckKeys(path, item, {"name", "model", "width", "height", "params", "lidar_from_cam", "time_offset"}, " in " + where);
      RigCamera c;
      c.name = As<std::string>(path, Required(path, item, "name"), where + ".name");
      if (c.name.empty() || c.name.find_first_of("/\\ ") != std::string::npos) {
        YamlFail(path, item["name"], where + ".name must be a folder name (no spaces or slashes)");
      }
      if (!names.insert(c.name).second) YamlFail(path, item["name"], "two cameras are named '" + c.name + "'");
      c.camera = CameraFromYaml(path, item, where);
      c.lidar_from_cam = RigidFromYaml(path, item, "lidar_from_cam");
      if (item["time_offset"]) c.time_offset = As<double>(path, item["time_offset"], where + ".time_offset");
      rig.cameras.push_back(c);
    }
  } else {
    const YAML::Node camera = Required(path, root, "camera");
    CheckKeys(path, camera, {"model", "width", "height", "params"}, " in camera");
    RigCamera& c = rig.cameras.at(0);
    c.camera = CameraFromYaml(path, camera, "camera");
    c.lidar_from_cam = RigidFromYaml(path, root, "lidar_from_cam");
    if (root["time_offset"]) c.time_offset = As<double>(path, root["time_offset"], "time_offset");
  }
  for (size_t k = 0; k < rig.cameras.size(); ++k) rig.cameras[k].camera.camera_id = static_cast<camera_t>(k + 1);
  return rig;
}

}  // namespace

Rig ReadRigYaml(const std::string& path) {
  const YAML::Node root = LoadRigYaml(path);
  CheckKeys(path, root, {"camera", "cameras", "lidar_from_cam", "time_offset"}, "");
  return RigFromYaml(path, root);
}

RigWithPoseFrame ReadRigYamlWithPoseFrame(const std::string& path) {
  const YAML::Node root = LoadRigYaml(path);
  CheckKeys(path, root, {"camera", "cameras", "lidar_from_cam", "time_offset", "pose_frame", "lidar_from_imu"}, "");
  RigWithPoseFrame result;
  result.rig = RigFromYaml(path, root);
  const std::string frame = root["pose_frame"] ? As<std::string>(path, root["pose_frame"], "pose_frame") : "lidar";
  if (frame != "lidar" && frame != "imu") YamlFail(path, root["pose_frame"], "pose_frame must be lidar or imu, not '" + frame + "'");
  result.poses_are_imu = frame == "imu";
  if (result.poses_are_imu) {
    result.lidar_from_imu = RigidFromYaml(path, root, "lidar_from_imu");
  } else if (root["lidar_from_imu"]) {
    YamlFail(path, root["lidar_from_imu"], "lidar_from_imu is used only with pose_frame: imu");
  }
  return result;
}

namespace {

void WriteCameraYaml(std::ostream& s, const RigCamera& c, const std::string& indent) {
  s << indent << "model: " << CameraModelName(c.camera.model_id) << "\n"
    << indent << "width: " << c.camera.width << "\n"
    << indent << "height: " << c.camera.height << "\n"
    << indent << "params: [";
  for (size_t i = 0; i < c.camera.params.size(); ++i) s << (i ? ", " : "") << c.camera.params[i];
  s << "]\n";
}

void WriteExtrinsicYaml(std::ostream& s, const RigCamera& c, const std::string& indent) {
  s << indent << "# x_lidar = lidar_from_cam * x_cam, row-major 4x4\n" << indent << "lidar_from_cam:\n";
  const Eigen::Matrix4d m = c.lidar_from_cam.ToMatrix4d();
  for (int r = 0; r < 4; ++r) {
    s << indent << "  - [" << m(r, 0) << ", " << m(r, 1) << ", " << m(r, 2) << ", " << m(r, 3) << "]\n";
  }
  s << indent << "# t_cam = t_lidar + time_offset (seconds)\n" << indent << "time_offset: " << c.time_offset << "\n";
}

}  // namespace

void WriteRigYaml(const std::string& path, const Rig& rig) {
  AtomicFile file(path, false);
  std::ostream& s = file.stream();
  s << std::setprecision(17);
  s << "# lvba rig: camera intrinsics (COLMAP model and parameter order), extrinsic, time offset\n";
  if (rig.cameras.size() == 1 && rig.cameras[0].name.empty()) {
    s << "camera:\n";
    WriteCameraYaml(s, rig.cameras[0], "  ");
    WriteExtrinsicYaml(s, rig.cameras[0], "");
  } else {
    s << "cameras:\n";
    for (const RigCamera& c : rig.cameras) {
      s << "  - name: " << c.name << "\n";
      WriteCameraYaml(s, c, "    ");
      WriteExtrinsicYaml(s, c, "    ");
    }
  }
  file.Commit();
}

Dataset ReadFolderDataset(const std::string& dir) {
  Dataset dataset;
  dataset.root = dir;
  dataset.format = "folder";
  dataset.rig = ReadRigYaml(dir + "/rig.yaml");

  const std::string lidar_poses_path = dir + "/lidar/poses.txt";
  const std::vector<TimedPose> lidar_poses = ReadTumFile(lidar_poses_path);
  if (lidar_poses.empty()) throw FormatError(lidar_poses_path + ": no poses");
  CheckTimestampsIncrease(lidar_poses, lidar_poses_path);
  const std::vector<std::string> scans = SortedFilesIn(dir + "/lidar/scans", IsScanFile);
  if (scans.size() != lidar_poses.size()) {
    throw FormatError(dir + "/lidar/scans: has " + std::to_string(scans.size()) +
                      " scan files (.bin/.pcd/.ply) but " + lidar_poses_path + " has " +
                      std::to_string(lidar_poses.size()) + " poses");
  }
  std::vector<bool> keep(scans.size(), true);
  for (size_t i = 0; i < scans.size(); ++i) {
    if (fs::file_size(scans[i]) == 0) {
      keep[i] = false;
      dataset.warnings.push_back(scans[i] + ": empty scan, LiDAR frame skipped");
      continue;
    }
    dataset.lidar_frames.push_back({lidar_poses[i].timestamp, lidar_poses[i].world_from_sensor, scans[i], true});
  }
  if (dataset.lidar_frames.empty()) throw FormatError(dir + "/lidar/scans: every scan is empty");

  const std::string images_path = dir + "/camera/images.txt";
  TextLineReader reader(images_path);
  std::set<std::string> names;
  std::string line;
  const std::vector<RigCamera>& rig_cameras = dataset.rig.cameras;
  std::vector<double> last_time(rig_cameras.size(), -std::numeric_limits<double>::infinity());
  while (reader.NextDataLine(&line)) {
    const std::vector<std::string> f = SplitFields(line);
    double t;
    if (f.size() != 2 || !ParseDouble(f[0], &t)) reader.Fail("expected 't name'");
    if (!names.insert(f[1]).second) reader.Fail("duplicate image name " + f[1]);
    CameraFrame frame;
    if (rig_cameras.size() > 1) {
      // A rig of several cameras: the name's first folder says which camera took it.
      const std::string folder = f[1].substr(0, f[1].find('/'));
      const auto it = std::find_if(rig_cameras.begin(), rig_cameras.end(), [&](const RigCamera& c) { return c.name == folder; });
      if (it == rig_cameras.end() || folder == f[1]) {
        reader.Fail("image " + f[1] + " is not in a camera's folder (expected CAMERA/FILE with CAMERA one of the rig's names)");
      }
      frame.camera = static_cast<uint32_t>(it - rig_cameras.begin());
    }
    frame.timestamp = t - rig_cameras[frame.camera].time_offset;
    if (!(frame.timestamp > last_time[frame.camera])) {
      reader.Fail("timestamps must increase strictly per camera (" + f[0] + " does not)");
    }
    last_time[frame.camera] = frame.timestamp;
    frame.name = f[1];
    frame.image_path = dir + "/camera/images/" + f[1];
    if (!fs::is_regular_file(frame.image_path)) reader.Fail("image file " + frame.image_path + " not found");
    dataset.camera_frames.push_back(frame);
  }
  if (dataset.camera_frames.empty()) throw FormatError(images_path + ": no images");

  const size_t num_images = dataset.camera_frames.size();
  const std::string camera_poses_path = dir + "/camera/poses.txt";
  if (fs::exists(camera_poses_path)) {
    const std::vector<TimedPose> poses = ReadTumFileWithCount(camera_poses_path, num_images, "images in " + images_path);
    for (size_t i = 0; i < num_images; ++i) dataset.camera_frames[i].world_from_cam = poses[i].world_from_sensor;
  } else {
    // No camera poses: the camera rides on the LiDAR trajectory (interpolated at the image time).
    for (CameraFrame& frame : dataset.camera_frames) {
      frame.world_from_cam = InterpolatePose(lidar_poses, frame.timestamp) * rig_cameras[frame.camera].lidar_from_cam;
    }
  }

  if (fs::is_directory(dir + "/gt")) {
    GroundTruth gt;
    if (fs::exists(dir + "/gt/lidar_poses.txt")) {
      const std::vector<Rigid3d> all = PosesOnly(ReadTumFileWithCount(dir + "/gt/lidar_poses.txt", lidar_poses.size(), "LiDAR poses"));
      for (size_t i = 0; i < all.size(); ++i) {
        if (keep[i]) gt.world_from_lidar.push_back(all[i]);
      }
    }
    if (fs::exists(dir + "/gt/camera_poses.txt")) {
      gt.world_from_cam = PosesOnly(ReadTumFileWithCount(dir + "/gt/camera_poses.txt", num_images, "images"));
    }
    if (fs::exists(dir + "/gt/exposures.txt")) {
      const std::string path = dir + "/gt/exposures.txt";
      TextLineReader gt_reader(path);
      while (gt_reader.NextDataLine(&line)) {
        const std::vector<std::string> f = SplitFields(line);
        double eps;
        if (f.size() != 2 || !ParseDouble(f[1], &eps) || !(eps > 0)) gt_reader.Fail("expected 'name eps' with eps > 0");
        if (names.count(f[0]) == 0) gt_reader.Fail("image " + f[0] + " is not in " + images_path);
        gt.exposures[f[0]] = eps;
      }
    }
    dataset.ground_truth = gt;
  }
  SortImagesAndNumberShots(&dataset);
  return dataset;
}

void WriteFolderDataset(const std::string& dir, const Dataset& dataset) {
  for (const char* sub : {"lidar/scans", "camera/images"}) fs::create_directories(dir + "/" + sub);
  WriteRigYaml(dir + "/rig.yaml", dataset.rig);
  std::vector<TimedPose> lidar_poses, camera_poses;
  for (const LidarFrame& f : dataset.lidar_frames) {
    lidar_poses.push_back({f.timestamp, f.world_from_lidar});
    LinkInto(f.scan_path, dir + "/lidar/scans/" + fs::path(f.scan_path).filename().string());
  }
  WriteTumFile(dir + "/lidar/poses.txt", lidar_poses);
  {
    AtomicFile file(dir + "/camera/images.txt", false);
    file.stream() << "# t name (camera clock; t_cam = t_lidar + time_offset)\n" << std::setprecision(17);
    for (const CameraFrame& f : dataset.camera_frames) {
      const double t_cam = f.timestamp + dataset.rig.cameras[f.camera].time_offset;
      file.stream() << t_cam << " " << f.name << "\n";
      const std::string destination = dir + "/camera/images/" + f.name;
      fs::create_directories(fs::path(destination).parent_path());
      LinkInto(f.image_path, destination);
      camera_poses.push_back({t_cam, f.world_from_cam});
    }
    file.Commit();
  }
  WriteTumFile(dir + "/camera/poses.txt", camera_poses);
  if (!dataset.ground_truth) return;
  const GroundTruth& gt = *dataset.ground_truth;
  fs::create_directories(dir + "/gt");
  auto write_poses = [&](const std::string& path, const std::vector<Rigid3d>& poses, auto time_of) {
    std::vector<TimedPose> timed;
    for (size_t i = 0; i < poses.size(); ++i) timed.push_back({time_of(i), poses[i]});
    WriteTumFile(path, timed);
  };
  if (!gt.world_from_lidar.empty()) {
    write_poses(dir + "/gt/lidar_poses.txt", gt.world_from_lidar, [&](size_t i) { return dataset.lidar_frames[i].timestamp; });
  }
  if (!gt.world_from_cam.empty()) {
    write_poses(dir + "/gt/camera_poses.txt", gt.world_from_cam,
                [&](size_t i) { return dataset.camera_frames[i].timestamp + dataset.CameraOf(i).time_offset; });
  }
  AtomicFile file(dir + "/gt/exposures.txt", false);
  file.stream() << "# name exposure (relative; any common scale)\n" << std::setprecision(17);
  for (const auto& [name, eps] : gt.exposures) file.stream() << name << " " << eps << "\n";
  file.Commit();
}

}  // namespace lvba
