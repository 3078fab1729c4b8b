#include "dataset/dataset_loader.h"

#include <exception>
#include <filesystem>
#include <map>
#include <random>

#include "dataset/fastlivo2.h"
#include "dataset/folder_format.h"
#include "dataset/kitti_odometry.h"
#include "dataset/kitti_raw.h"
#include "dataset/rosbag_dataset.h"
#include "geometry/pose_noise.h"
#include "image/image_io.h"
#include "util/error.h"
#include "util/nearest_in_time.h"
#include "util/text_lines.h"
#include "util/parallel_for.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;

std::string PixelFormatName(const ImageReadInfo& info) {
  return std::to_string(info.source_bit_depth) + "-bit " + (info.source_channels == 1 ? "grey" : "colour");
}

// Every image decodes, has the camera's size and the first image's pixel format. A recording that
// mixes grey and colour (or 8- and 16-bit) frames is almost always two cameras' images in one folder,
// and their intensities are not comparable, so it is an error; a consistently grey or 16-bit
// recording is fine (read as three equal channels / scaled to 8 bits) and gets a warning.
// Decoded in parallel; the first bad image in frame order is the one reported.
void ValidateImages(Dataset* dataset) {
  const size_t n = dataset->camera_frames.size();
  std::vector<ImageReadInfo> infos(n);
  std::vector<int> widths(n, 0), heights(n, 0);
  std::vector<std::exception_ptr> errors(n);
  ParallelFor(static_cast<long>(n), [&](long i) {
    try {
      const ImageRgb8 image = ReadImageRgb8(dataset->camera_frames[i].image_path, &infos[i]);
      widths[i] = image.width, heights[i] = image.height;
    } catch (...) {
      errors[i] = std::current_exception();
    }
  });
  ImageReadInfo first;
  std::string first_path;
  for (size_t i = 0; i < n; ++i) {
    if (errors[i]) std::rethrow_exception(errors[i]);
    const CameraFrame& frame = dataset->camera_frames[i];
    ImageReadInfo info = infos[i];
    const Camera& camera = dataset->rig.cameras.at(frame.camera).camera;
    if (static_cast<uint64_t>(widths[i]) != camera.width || static_cast<uint64_t>(heights[i]) != camera.height) {
      throw FormatError(frame.image_path + ": image is " + std::to_string(widths[i]) + "x" +
                        std::to_string(heights[i]) + " but the camera is " + std::to_string(camera.width) + "x" +
                        std::to_string(camera.height));
    }
    info.source_channels = info.source_channels == 1 ? 1 : 3;  // alpha is dropped: RGBA counts as colour
    if (first_path.empty()) {
      first = info, first_path = frame.image_path;
    } else if (info.source_channels != first.source_channels || info.source_bit_depth != first.source_bit_depth) {
      throw FormatError(frame.image_path + ": " + PixelFormatName(info) + " image, but " + first_path + " is " +
                        PixelFormatName(first) + " (expected one pixel format for the whole recording)");
    }
  }
  if (first.source_channels == 1) {
    dataset->warnings.push_back(first_path + ": grey images; read as three equal channels (the radiance map is grey)");
  }
  if (first.source_bit_depth == 16) {
    dataset->warnings.push_back(first_path + ": 16-bit images; scaled to 8 bits (value / 257)");
  }
}

// Keeps the images for which keep(i) holds, with their ground truth; shots renumbered 0, 1, ...
// in the order they come.
template <typename Keep>
void KeepImages(Dataset* dataset, Keep keep) {
  std::optional<GroundTruth>& gt = dataset->ground_truth;
  const bool has_gt = gt && gt->world_from_cam.size() == dataset->camera_frames.size();
  std::vector<CameraFrame> kept;
  std::vector<Rigid3d> kept_gt;
  std::map<uint32_t, uint32_t> new_shot;
  for (size_t i = 0; i < dataset->camera_frames.size(); ++i) {
    if (!keep(i)) continue;
    CameraFrame f = dataset->camera_frames[i];
    f.shot = new_shot.emplace(f.shot, static_cast<uint32_t>(new_shot.size())).first->second;
    kept.push_back(f);
    if (has_gt) kept_gt.push_back(gt->world_from_cam[i]);
  }
  dataset->camera_frames = std::move(kept);
  if (has_gt) gt->world_from_cam = std::move(kept_gt);
}

// Keeps the camera frames named in `path` (their order stays the dataset's).
void KeepListedImages(const std::string& path, Dataset* dataset) {
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < dataset->camera_frames.size(); ++i) index[dataset->camera_frames[i].name] = i;
  std::vector<bool> keep(dataset->camera_frames.size(), false);
  for (const std::string& name : ReadImageList(path)) {
    const auto it = index.find(name);
    if (it == index.end()) throw FormatError(path + ": image " + name + " is not in the dataset " + dataset->root);
    keep[it->second] = true;
  }
  if (std::find(keep.begin(), keep.end(), true) == keep.end()) throw FormatError(path + ": lists no image");
  KeepImages(dataset, [&](size_t i) { return keep[i]; });
}

}  // namespace

std::set<std::string> ReadImageList(const std::string& path) {
  std::set<std::string> names;
  TextLineReader reader(path);
  std::string line;
  while (reader.NextDataLine(&line)) names.insert(Trim(line));
  if (names.empty()) throw FormatError(path + ": lists no image");
  return names;
}

bool IsNewKeyframe(const DatasetLoadOptions& options, const Rigid3d& last_kept, const Rigid3d& candidate) {
  return TranslationDifference(last_kept, candidate) >= options.keyframe_distance ||
         RotationDifferenceDeg(last_kept.rotation, candidate.rotation) >= options.keyframe_rotation_deg;
}

std::string DatasetLoadOptions::Check() const {
  const std::vector<std::string> formats = {"auto", "folder", "kitti_raw", "kitti_odometry", "fastlivo2", "rosbag"};
  if (std::find(formats.begin(), formats.end(), format) == formats.end()) {
    return "format must be auto, folder, kitti_raw, kitti_odometry, fastlivo2 or rosbag, not '" + format + "'";
  }
  const std::string rosbag_problem = rosbag.Check();
  if (!rosbag_problem.empty()) return rosbag_problem;
  if (first_frame < 0) return "the first frame must be >= 0";
  if (last_frame >= 0 && last_frame <= first_frame) return "the frame range a:b needs b > a";
  if (!(keyframe_distance >= 0)) return "keyframe_distance must be >= 0";
  if (!(keyframe_rotation_deg >= 0)) return "keyframe_rotation_deg must be >= 0";
  if (!(perturb_cameras_m >= 0) || !(perturb_cameras_deg >= 0)) return "--perturb-cameras needs M,DEG >= 0";
  return "";
}

void ParseFrameRange(const std::string& text, DatasetLoadOptions* options) {
  const size_t colon = text.find(':');
  const std::string a = colon == std::string::npos ? text : text.substr(0, colon);
  const std::string b = colon == std::string::npos ? "" : text.substr(colon + 1);
  long long first = 0, last = -1;
  if ((!a.empty() && !ParseInt64(a, &first)) || (!b.empty() && !ParseInt64(b, &last))) {
    throw OptionError("--frames: expected 'a:b' with whole numbers, got '" + text + "'");
  }
  if (colon == std::string::npos) last = first + 1;
  options->first_frame = static_cast<int>(first);
  options->last_frame = static_cast<int>(last);
  const std::string problem = options->Check();
  if (!problem.empty()) throw OptionError("--frames " + text + ": " + problem);
}

std::string DetectDatasetFormat(const std::string& dir) {
  const std::string extension = fs::path(dir).extension().string();
  if (extension == ".bag") {
    if (!fs::is_regular_file(dir)) throw IoError(dir + ": bag file not found");
    return "rosbag";
  }
  if (extension == ".db3" || extension == ".mcap") {
    throw FormatError(dir + ": a ROS 2 bag; lvba reads ROS1 bags (.bag): convert it first (e.g. `rosbags-convert`)");
  }
  if (!fs::is_directory(dir)) throw IoError(dir + ": dataset folder not found");
  if (LooksLikeFastLivo2(dir)) return "fastlivo2";
  if (fs::exists(dir + "/rig.yaml")) return "folder";
  if (fs::is_directory(dir + "/oxts")) return "kitti_raw";
  if (fs::exists(dir + "/calib.txt") && fs::exists(dir + "/times.txt")) return "kitti_odometry";
  throw IoError(dir + ": unknown dataset layout (looked for all_image/ + all_pcd_body/, rig.yaml, oxts/, or "
                      "calib.txt + times.txt; "
                      "pass --format)");
}

void SelectFrames(const DatasetLoadOptions& options, Dataset* dataset) {
  if (!options.image_list.empty()) KeepListedImages(options.image_list, dataset);
  KeepImages(dataset, [](size_t) { return true; });  // shots numbered 0, 1, ... in time order
  const std::vector<CameraFrame>& cameras = dataset->camera_frames;
  // --frames and the keyframe test count shots (one image each for a one-camera rig) and look at
  // the shot's first image (the rig's first camera where it has one).
  std::vector<size_t> shot_image;
  for (size_t i = 0; i < cameras.size(); ++i) {
    if (cameras[i].shot == shot_image.size()) shot_image.push_back(i);
  }
  const int n = static_cast<int>(shot_image.size());
  const int first = options.first_frame;
  const int last = options.last_frame < 0 ? n : std::min(options.last_frame, n);
  if (first >= last) {
    throw OptionError("--frames " + std::to_string(options.first_frame) + ":" + std::to_string(options.last_frame) +
                      " selects no frame of the " + std::to_string(n) + " camera frames");
  }
  std::vector<bool> keep_shot(shot_image.size(), false);
  int last_kept = -1;
  for (int k = first; k < last; ++k) {
    if (last_kept >= 0 && options.select_keyframes &&
        !IsNewKeyframe(options, cameras[shot_image[last_kept]].world_from_cam, cameras[shot_image[k]].world_from_cam)) {
      continue;
    }
    keep_shot[k] = true;
    last_kept = k;
  }
  KeepImages(dataset, [&](size_t i) { return keep_shot[dataset->camera_frames[i].shot]; });
  SelectLidarFrames(dataset);
}

void SelectLidarFrames(Dataset* dataset) {
  const std::vector<CameraFrame>& cameras = dataset->camera_frames;
  std::optional<GroundTruth>& gt = dataset->ground_truth;
  std::vector<LidarFrame>& lidars = dataset->lidar_frames;
  auto time_of = [](const LidarFrame& f) { return f.timestamp; };
  const size_t begin = NearestInTime(lidars, cameras.front().timestamp, time_of);
  const size_t end = NearestInTime(lidars, cameras.back().timestamp, time_of) + 1;
  std::vector<bool> is_keyframe(lidars.size(), false);
  for (const CameraFrame& c : cameras) is_keyframe[NearestInTime(lidars, c.timestamp, time_of)] = true;
  std::vector<LidarFrame> new_lidars;
  std::vector<Rigid3d> new_gt_lidars;
  for (size_t i = begin; i < end; ++i) {
    LidarFrame f = lidars[i];
    f.keyframe = is_keyframe[i];
    new_lidars.push_back(f);
    if (gt && !gt->world_from_lidar.empty()) new_gt_lidars.push_back(gt->world_from_lidar[i]);
  }
  lidars = std::move(new_lidars);
  if (gt && !gt->world_from_lidar.empty()) gt->world_from_lidar = std::move(new_gt_lidars);
}

Dataset LoadDataset(const std::string& dir, const DatasetLoadOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw OptionError(problem);
  const std::string format = options.format == "auto" ? DetectDatasetFormat(dir) : options.format;
  Dataset dataset;
  if (format == "folder") {
    dataset = ReadFolderDataset(dir);
  } else if (format == "fastlivo2") {
    dataset = ReadFastLivo2(dir);
  } else if (format == "kitti_raw") {
    dataset = ReadKittiRaw(dir, options.kitti_cameras);
  } else if (format == "rosbag") {
    dataset = ReadRosbag(dir, options);  // selects the frames while it reads
  } else {
    dataset = ReadKittiOdometry(dir, options.initial_poses);
  }
  for (const std::string& file : {options.initial_poses, options.image_list}) {
    if (!file.empty()) dataset.outside_files.push_back(file);
  }
  for (size_t k = 0; k < dataset.rig.cameras.size(); ++k) dataset.rig.cameras[k].camera.camera_id = static_cast<camera_t>(k + 1);
  if (dataset.lidar_frames.empty()) throw FormatError(dir + ": no LiDAR frames");
  if (dataset.camera_frames.empty()) throw FormatError(dir + ": no camera frames");
  if (format != "rosbag") {
    SortImagesAndNumberShots(&dataset);
    SelectFrames(options, &dataset);
  }
  if (options.perturb_cameras_m > 0 || options.perturb_cameras_deg > 0) {
    for (CameraFrame& frame : dataset.camera_frames) {
      // Seeded by the image's name (FNV-1a), so a chunk's run draws the same error for an image
      // as the whole run does.
      uint32_t seed = 2166136261u;
      for (unsigned char c : frame.name) seed = (seed ^ c) * 16777619u;
      std::mt19937 rng(seed);
      frame.world_from_cam = frame.world_from_cam * RandomPoseError(&rng, options.perturb_cameras_m, options.perturb_cameras_deg, true);
    }
  }
  if (options.validate_images) ValidateImages(&dataset);
  return dataset;
}

}  // namespace lvba
