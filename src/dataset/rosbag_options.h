#pragma once
// What `--format rosbag` needs besides the bag: the rig, which topics hold what, and where the
// selected frames are unpacked (dataset/rosbag_dataset.h).

#include <string>

namespace lvba {

struct RosbagOptions {
  // rig.yaml (camera, lidar_from_cam, time_offset; optionally pose_frame: imu with
  // lidar_from_imu). Empty: rig.yaml beside the bag.
  std::string rig_path;
  // Empty: the only topic of the bag of the right type (PointCloud2 or livox CustomMsg; Image or
  // CompressedImage; Odometry or PoseStamped). With several, the error lists them.
  std::string lidar_topic, image_topic, pose_topic;
  // Where the selected scans and images are written once, under a key of the bag and every option
  // that changes them; a later run with the same key reads them without opening the bag. Empty:
  // BAG.lvba/ beside the bag.
  std::string cache_dir;
  // Two consecutive poses further apart than this do not interpolate a frame between them: a pose
  // stream with a hole is an error, not a guess (seconds; 1 s keeps 1 Hz GNSS/INS usable).
  double max_pose_gap = 1.0;

  // Empty when valid, else which option is out of range.
  std::string Check() const { return max_pose_gap > 0 ? "" : "rosbag max_pose_gap must be > 0"; }
};

}  // namespace lvba
