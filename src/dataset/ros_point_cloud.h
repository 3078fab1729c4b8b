#pragma once
// LiDAR sweeps from ROS messages: sensor_msgs/PointCloud2 (by its field table) and
// livox_ros_driver[2]/CustomMsg (decoded by its stored definition), with each point's time.
// Kept free of ROS headers: rosbag_dataset.cc hands over the fields.

#include <cstdint>
#include <string>
#include <vector>

#include "dataset/ros_message_definition.h"
#include "lidar/scan.h"

namespace lvba {

struct DecodedSweep {
  double stamp = 0;  // header stamp, s
  Scan points;       // finite points other than the origin (drivers write NaN or 0 for no return)
  std::vector<double> times;  // absolute s per point, or empty when the message has none
  std::string time_field;     // which field gave them ("time", "t", "offset_time", "timestamp", "")
  size_t dropped = 0;         // NaN, infinite or origin points
};

struct PointField {
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = 0;  // sensor_msgs/PointField: INT8=1 UINT8 INT16 UINT16 INT32 UINT32 FLOAT32 FLOAT64=8
  uint32_t count = 1;
};

struct PointCloud2View {
  double stamp = 0;
  std::vector<PointField> fields;
  uint32_t point_step = 0, num_points = 0;  // num_points = width * height
  uint32_t row_step = 0, width = 0;
  bool is_bigendian = false;
  const uint8_t* data = nullptr;
  size_t size = 0;
};

// Throws FormatError naming `where` (bag, topic, stamp): no x/y/z, big-endian data, a buffer
// shorter than the field table says.
DecodedSweep DecodePointCloud2(const PointCloud2View& cloud, const std::string& where);

// A decoded livox CustomMsg (header, timebase ns, points[] with offset_time ns after timebase,
// x y z, reflectivity); throws FormatError naming `where` when a field is missing.
DecodedSweep DecodeLivoxCustomMsg(const RosValue& message, const std::string& where);

}  // namespace lvba
