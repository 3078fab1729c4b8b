#pragma once
// ROS1 bags as input (`--format rosbag`, chosen by --format auto for a .bag file), read with
// Debian's rosbag_storage (format 2.0, BZ2/LZ4 chunks, the index); ROS headers stay in the .cc.
//
//   scans   sensor_msgs/PointCloud2 (x y z, intensity or reflectivity, and the per-point time field
//           in use: `time` float s after the header stamp (Velodyne), `t` uint32 ns after it
//           (Ouster), `offset_time` uint32 ns after it (Livox), `timestamp` float64 absolute s
//           (Hesai)), or livox_ros_driver[2]/CustomMsg decoded from the definition in the bag.
//           With per-point times each sweep is moved to the pose at its header stamp, point by
//           point along the pose trajectory; without them it is used as it is.
//   images  sensor_msgs/Image (dataset/ros_image.h) or CompressedImage (jpeg, png); an image is
//           named by its header stamp, "<sec>.<nsec>.png".
//   poses   nav_msgs/Odometry or geometry_msgs/PoseStamped, world_from_lidar, or world_from_imu
//           with rig.yaml's `pose_frame: imu`; or a TUM file (--initial-poses). Interpolated at
//           each scan's and image's time (the camera's through the rig's time_offset).
//
// One pass over the bag in recording order. Frames are selected while it is read (image list,
// --frames over the image topic's messages in order, keyframes), each image once the poses reach
// its time, so an image that is not kept is never decoded; kept scans and images are written to
// the cache folder (RosbagOptions::cache_dir) and the pass stops once the selection is complete.
// Memory holds the poses and the few messages waiting for them. Frames before the first or after
// the last pose are dropped with a warning; a frame inside a pose gap > max_pose_gap is an error.

#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "dataset/dataset_loader.h"

namespace lvba {

struct BagTopic {
  std::string topic, type;
  size_t count = 0;
  double first_time = 0, last_time = 0;  // record times, from the index
};

// Every topic of the bag, from its index alone (nothing is decompressed). Throws IoError /
// FormatError naming the bag (unindexed bags: run `rosbag reindex`).
std::vector<BagTopic> ListBagTopics(const std::string& bag_path);

Dataset ReadRosbag(const std::string& bag_path, const DatasetLoadOptions& options);

}  // namespace lvba
