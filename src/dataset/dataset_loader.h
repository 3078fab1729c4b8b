#pragma once
// One entry point for every input format, plus frame selection:
//   --frames a:b   camera frames a (inclusive) to b (exclusive), Python-style; empty ends mean
//                  "from the start" / "to the end".
//   --images FILE  only the camera frames named in FILE (one image name per line, '#' comments),
//                  before the range and keyframes: how a chunk of a long recording is selected
//                  (lvba chunk-plan), so that every chunk job reads the original dataset.
//   keyframes      a camera frame is kept when the camera moved >= keyframe_distance metres or
//                  turned >= keyframe_rotation_deg since the last kept frame. The defaults suit
//                  10 Hz rigs: a car at 36 km/h (1 m per frame) keeps every frame, a walking
//                  handheld rig (0.1 m per frame) about every third.
//   LiDAR frames   all frames whose time lies within the kept camera frames' span (plus the nearest
//                  one at each end) stay for the LiDAR map; those nearest to a kept camera frame
//                  are marked as keyframes.

#include <set>
#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "dataset/rosbag_options.h"

namespace lvba {

struct DatasetLoadOptions {
  // "auto", "folder", "kitti_raw", "kitti_odometry", "fastlivo2", "rosbag".
  std::string format = "auto";
  // KITTI odometry: TUM world_from_lidar poses replacing the ground truth as initial poses.
  // rosbag: TUM poses replacing the pose topic (in the rig's pose_frame).
  std::string initial_poses;
  RosbagOptions rosbag;
  // KITTI raw: the cameras of the rig (0-3; 2 and 3 are the colour pair). With several, image
  // names are prefixed by their folder (image_02/0000000000.png).
  std::vector<int> kitti_cameras = {2};
  // Camera frame range [first_frame, last_frame); last_frame < 0 means to the end.
  int first_frame = 0;
  int last_frame = -1;
  // A file of image names to keep (empty: all).
  std::string image_list;
  bool select_keyframes = true;
  double keyframe_distance = 0.2;
  double keyframe_rotation_deg = 2.0;
  // Decode every kept image once to check it is readable and of the rig's size.
  bool validate_images = true;
  // `lvba simulate`'s pose noise (geometry/pose_noise.h, Gaussian, in the camera frame, seeded by
  // the image name) applied to every kept camera's input pose: a bad start on real data
  // (--perturb-cameras).
  double perturb_cameras_m = 0, perturb_cameras_deg = 0;

  // Empty when valid, else which option is out of range.
  std::string Check() const;
};

// Parses "a:b", "a:", ":b" or "a" (a single frame) into the options' frame range.
void ParseFrameRange(const std::string& text, DatasetLoadOptions* options);

// "rosbag" for a .bag file, "fastlivo2" when DIR/all_image/ and DIR/all_pcd_body/ exist, "folder" when DIR/rig.yaml exists, "kitti_raw" when DIR/oxts exists, "kitti_odometry" when
// DIR/calib.txt and DIR/times.txt exist; throws IoError otherwise, saying what was looked for.
std::string DetectDatasetFormat(const std::string& dir);

Dataset LoadDataset(const std::string& dir, const DatasetLoadOptions& options = {});

// Applies the frame range and keyframe selection (part of LoadDataset; exposed for tests).
void SelectFrames(const DatasetLoadOptions& options, Dataset* dataset);

// The pieces of SelectFrames for a reader that selects while it streams (rosbag):
// the keyframe test against the last kept camera pose,
bool IsNewKeyframe(const DatasetLoadOptions& options, const Rigid3d& last_kept, const Rigid3d& candidate);
// the names of an --images file (IoError / FormatError naming the file and line),
std::set<std::string> ReadImageList(const std::string& path);
// and the LiDAR frames for the kept camera frames (those within their span plus the nearest at
// each end; the nearest to a camera frame marked as keyframes).
void SelectLidarFrames(Dataset* dataset);

}  // namespace lvba
