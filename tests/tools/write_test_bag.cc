// Writes any dataset lvba reads (a simulated folder, the KITTI raw drive) as a ROS1 bag, the way
// drivers and front-ends record them, with rosbag_storage's writer: the tests' source of bags of
// every message kind, time convention and compression.
//
//   lvba_write_test_bag --dataset DIR --out REC.bag [--compression none|lz4|bz2]
//     [--lidar pointcloud2|livox|livox2] [--time velodyne|ouster|hesai|livox|none] [--skew]
//     [--image rgb8|bgr8|mono8|bayer_rggb8|jpeg|png|OTHER] [--pose odometry|posestamped]
//     [--pose-frame lidar|imu] [--second-camera-topic] [--frames a:b]
// (--image OTHER writes empty images of that encoding name: an unknown encoding for the readers.)
//
// Per-point times: KITTI raw scans get their real sweep times (timestamps_start/_end.txt and the
// azimuth); other scans, being instantaneous, get the azimuth's time within a 0.1 s sweep that
// starts at the stamp, and with --skew each point is moved to where the sensor at that time saw it, so a
// reader that compensates the motion with the right times gets the original scan back. Simulated
// times are shifted by kSimulatedEpoch (below).
// rig.yaml is written beside the bag (with pose_frame: imu and a made-up lidar_from_imu for
// --pose-frame imu, KITTI's own for KITTI).

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <rosbag/bag.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>

#include "dataset/dataset_loader.h"
#include "dataset/folder_format.h"
#include "dataset/kitti_calib.h"
#include "dataset/kitti_raw.h"
#include "geometry/timed_pose.h"
#include "image/image_io.h"
#include "lidar/scan_io.h"
#include "lidar/sweep_deskew.h"
#include "util/text_lines.h"

// livox_ros_driver/CustomMsg, declared here as its driver declares it (no Debian package has it).
namespace livox_ros_driver {
struct CustomPoint {
  uint32_t offset_time = 0;
  float x = 0, y = 0, z = 0;
  uint8_t reflectivity = 0, tag = 0, line = 0;
};
struct CustomMsg {
  std_msgs::Header header;
  uint64_t timebase = 0;
  uint32_t point_num = 0;
  uint8_t lidar_id = 0;
  uint8_t rsvd[3] = {0, 0, 0};
  std::vector<CustomPoint> points;
};
}  // namespace livox_ros_driver

// livox_ros_driver2 (Mid-360, HAP) publishes the same layout under its own package name.
namespace livox_ros_driver2 {
struct CustomMsg : livox_ros_driver::CustomMsg {};
}  // namespace livox_ros_driver2

namespace ros {
namespace message_traits {
template <>
struct MD5Sum<livox_ros_driver::CustomMsg> {
  static const char* value() { return "e4d6829bdfe657cb6c21a746c86b21a6"; }
  static const char* value(const livox_ros_driver::CustomMsg&) { return value(); }
};
template <>
struct DataType<livox_ros_driver::CustomMsg> {
  static const char* value() { return "livox_ros_driver/CustomMsg"; }
  static const char* value(const livox_ros_driver::CustomMsg&) { return value(); }
};
template <>
struct Definition<livox_ros_driver::CustomMsg> {
  static const char* value() {
    return "# Livox publish pointcloud msg format.\n\n"
           "Header header             # ROS standard message header\n"
           "uint64 timebase           # The time of first point\n"
           "uint32 point_num          # Total number of pointclouds\n"
           "uint8  lidar_id           # Lidar device id number\n"
           "uint8[3]  rsvd            # Reserved use\n"
           "CustomPoint[] points      # Pointcloud data\n\n"
           "================================================================================\n"
           "MSG: std_msgs/Header\n"
           "uint32 seq\ntime stamp\nstring frame_id\n\n"
           "================================================================================\n"
           "MSG: livox_ros_driver/CustomPoint\n"
           "uint32 offset_time      # offset time relative to the base time\n"
           "float32 x               # X axis, unit:m\n"
           "float32 y               # Y axis, unit:m\n"
           "float32 z               # Z axis, unit:m\n"
           "uint8 reflectivity      # reflectivity, 0~255\n"
           "uint8 tag               # livox tag\n"
           "uint8 line              # laser number in lidar\n";
  }
  static const char* value(const livox_ros_driver::CustomMsg&) { return value(); }
};
template <>
struct MD5Sum<livox_ros_driver2::CustomMsg> {
  static const char* value() { return "e4d6829bdfe657cb6c21a746c86b21a6"; }
  static const char* value(const livox_ros_driver2::CustomMsg&) { return value(); }
};
template <>
struct DataType<livox_ros_driver2::CustomMsg> {
  static const char* value() { return "livox_ros_driver2/CustomMsg"; }
  static const char* value(const livox_ros_driver2::CustomMsg&) { return value(); }
};
template <>
struct Definition<livox_ros_driver2::CustomMsg> {
  static const char* value() {
    static const std::string text = [] {
      std::string d = Definition<livox_ros_driver::CustomMsg>::value();
      const std::string from = "MSG: livox_ros_driver/", to = "MSG: livox_ros_driver2/";
      d.replace(d.find(from), from.size(), to);
      return d;
    }();
    return text.c_str();
  }
  static const char* value(const livox_ros_driver2::CustomMsg&) { return value(); }
};
}  // namespace message_traits
namespace serialization {
template <>
struct Serializer<livox_ros_driver::CustomPoint> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.offset_time), stream.next(m.x), stream.next(m.y), stream.next(m.z);
    stream.next(m.reflectivity), stream.next(m.tag), stream.next(m.line);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};
template <>
struct Serializer<livox_ros_driver::CustomMsg> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.header), stream.next(m.timebase), stream.next(m.point_num), stream.next(m.lidar_id);
    for (int i = 0; i < 3; ++i) stream.next(m.rsvd[i]);
    stream.next(m.points);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};
template <>
struct Serializer<livox_ros_driver2::CustomMsg> : Serializer<livox_ros_driver::CustomMsg> {};
}  // namespace serialization
}  // namespace ros

namespace {

using namespace lvba;
namespace fs = std::filesystem;

struct Args {
  std::string dataset, out, compression = "lz4", lidar = "pointcloud2", time = "velodyne", image = "rgb8",
                            pose = "odometry", pose_frame = "lidar";
  std::string frames;  // --frames a:b of the source dataset
  bool skew = false;
  bool second_camera_topic = false;  // the images again on /camera2/image (a bag with two)
};

// A made-up IMU mounting for --pose-frame imu on datasets without one: turned and offset enough
// that a reader which ignores it is centimetres and degrees off.
Rigid3d MadeUpLidarFromImu() {
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.2, 0.3, 1).normalized())),
                 Eigen::Vector3d(0.3, -0.2, 0.15));
}

// Simulated recordings start at t = 0, which ROS time cannot go below; they are recorded as if
// on 2023-11-14 (kSimulatedEpoch s), as real bags are, which also exercises stamps of 10 digits.
constexpr double kSimulatedEpoch = 1700000000.0;
double g_time_base = 0;

ros::Time Stamp(double t) { return ros::Time(t + g_time_base); }

void AddField(sensor_msgs::PointCloud2* cloud, const std::string& name, uint8_t type, uint32_t size) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = cloud->point_step;
  f.datatype = type;
  f.count = 1;
  cloud->fields.push_back(f);
  cloud->point_step += size;
}

template <typename T>
void Put(std::vector<uint8_t>* data, size_t offset, T value) {
  std::memcpy(data->data() + offset, &value, sizeof(T));
}

// Sweep timing of a KITTI raw frame (its start and end), by scan index.
struct Sweeps {
  std::vector<double> start, end;
};

Sweeps KittiSweeps(const std::string& drive) {
  Sweeps s;
  for (auto [name, list] : {std::pair{"start", &s.start}, std::pair{"end", &s.end}}) {
    TextLineReader reader(drive + "/velodyne_points/timestamps_" + name + ".txt");
    std::string line;
    while (reader.NextDataLine(&line)) list->push_back(ParseKittiTimestamp(line, "kitti"));
  }
  return s;
}

int Main(const Args& a) {
  DatasetLoadOptions load;
  load.select_keyframes = false;
  load.validate_images = false;
  if (!a.frames.empty()) ParseFrameRange(a.frames, &load);
  const Dataset d = LoadDataset(a.dataset, load);
  const bool kitti = d.format == "kitti_raw";
  if (!d.lidar_frames.empty() && d.lidar_frames.front().timestamp < 1e6) g_time_base = kSimulatedEpoch;
  const Sweeps sweeps = kitti ? KittiSweeps(d.root) : Sweeps{};

  Rigid3d lidar_from_imu;
  if (a.pose_frame == "imu") {
    lidar_from_imu = kitti ? KittiCalibFile(fs::path(d.root).parent_path().string() + "/calib_imu_to_velo.txt").RigidFromRT("R", "T")
                           : MadeUpLidarFromImu();
  }
  // The lidar trajectory, one sample beyond each end (as InterpolatePose continues it), so every
  // sweep and image lies inside the poses.
  std::vector<TimedPose> track;
  for (const LidarFrame& f : d.lidar_frames) track.push_back({f.timestamp, f.world_from_lidar});
  std::vector<TimedPose> written = track;
  if (track.size() >= 2) {
    const double t0 = track.front().timestamp - (track[1].timestamp - track[0].timestamp);
    const double t1 = track.back().timestamp + (track.back().timestamp - track[track.size() - 2].timestamp);
    written.insert(written.begin(), {t0, InterpolatePose(track, t0)});
    written.push_back({t1, InterpolatePose(track, t1)});
  }

  rosbag::Bag bag;
  bag.open(a.out, rosbag::bagmode::Write);
  bag.setCompression(a.compression == "bz2"   ? rosbag::compression::BZ2
                     : a.compression == "lz4" ? rosbag::compression::LZ4
                                              : rosbag::compression::Uncompressed);
  uint32_t seq = 0;
  for (const TimedPose& p : written) {
    const Rigid3d pose = a.pose_frame == "imu" ? p.world_from_sensor * lidar_from_imu : p.world_from_sensor;
    geometry_msgs::Pose m;
    m.position.x = pose.translation.x(), m.position.y = pose.translation.y(), m.position.z = pose.translation.z();
    m.orientation.w = pose.rotation.w(), m.orientation.x = pose.rotation.x(), m.orientation.y = pose.rotation.y(),
    m.orientation.z = pose.rotation.z();
    if (a.pose == "odometry") {
      nav_msgs::Odometry o;
      o.header.stamp = Stamp(p.timestamp), o.header.seq = seq++, o.header.frame_id = "world";
      o.pose.pose = m;
      bag.write("/odometry", o.header.stamp, o);
    } else {
      geometry_msgs::PoseStamped o;
      o.header.stamp = Stamp(p.timestamp), o.header.seq = seq++, o.header.frame_id = "world";
      o.pose = m;
      bag.write("/pose", o.header.stamp, o);
    }
  }

  for (size_t i = 0; i < d.lidar_frames.size(); ++i) {
    const LidarFrame& f = d.lidar_frames[i];
    const Scan raw = ReadScan(f.scan_path).points;  // KITTI: as recorded, not compensated
    std::vector<double> times(raw.size(), f.timestamp);
    Scan points = raw;
    for (size_t k = 0; k < raw.size(); ++k) {
      const double fraction = SweepFraction(raw[k].Position(), true);
      if (kitti) {
        const size_t index = std::stoul(fs::path(f.scan_path).stem().string());
        times[k] = sweeps.start[index] + fraction * (sweeps.end[index] - sweeps.start[index]);
      } else {
        times[k] = f.timestamp + fraction * 0.1;
        if (a.skew) {
          const Eigen::Vector3d seen =
              InterpolatePose(track, times[k]).Inverse() * (f.world_from_lidar * raw[k].Position());
          points[k].x = float(seen.x()), points[k].y = float(seen.y()), points[k].z = float(seen.z());
        }
      }
    }
    const ros::Time stamp = Stamp(f.timestamp);
    if (a.lidar == "livox" || a.lidar == "livox2") {
      livox_ros_driver::CustomMsg m;
      m.header.stamp = stamp, m.header.frame_id = "livox_frame";
      double base = stamp.toSec();
      for (double t : times) base = std::min(base, t);
      const ros::Time base_stamp = Stamp(base);
      m.timebase = uint64_t(base_stamp.sec) * 1000000000ULL + base_stamp.nsec;
      for (size_t k = 0; k < points.size(); ++k) {
        livox_ros_driver::CustomPoint p;
        p.offset_time = uint32_t(std::max(0LL, std::llround((times[k] + g_time_base - base_stamp.toSec()) * 1e9)));
        p.x = points[k].x, p.y = points[k].y, p.z = points[k].z;
        p.reflectivity = uint8_t(std::clamp(points[k].intensity * 255.f, 0.f, 255.f));
        m.points.push_back(p);
      }
      m.point_num = uint32_t(m.points.size());
      if (a.lidar == "livox2") {
        livox_ros_driver2::CustomMsg m2;
        static_cast<livox_ros_driver::CustomMsg&>(m2) = m;
        bag.write("/livox/lidar", stamp, m2);
      } else {
        bag.write("/livox/lidar", stamp, m);
      }
      continue;
    }
    sensor_msgs::PointCloud2 cloud;
    cloud.header.stamp = stamp, cloud.header.frame_id = "lidar";
    AddField(&cloud, "x", 7, 4), AddField(&cloud, "y", 7, 4), AddField(&cloud, "z", 7, 4), AddField(&cloud, "intensity", 7, 4);
    if (a.time == "velodyne") AddField(&cloud, "time", 7, 4);
    if (a.time == "ouster") AddField(&cloud, "t", 6, 4);
    if (a.time == "livox") AddField(&cloud, "offset_time", 6, 4);
    if (a.time == "hesai") AddField(&cloud, "timestamp", 8, 8);
    const double earliest = *std::min_element(times.begin(), times.end());
    // Ouster and Livox count from the sweep's start, which their drivers put in the stamp.
    if (a.time == "ouster" || a.time == "livox") cloud.header.stamp = Stamp(earliest);
    const double reference = cloud.header.stamp.toSec() - g_time_base;
    cloud.height = 1, cloud.width = uint32_t(points.size()), cloud.is_dense = true, cloud.is_bigendian = false;
    cloud.row_step = cloud.width * cloud.point_step;
    cloud.data.resize(size_t(cloud.row_step));
    for (size_t k = 0; k < points.size(); ++k) {
      const size_t o = k * cloud.point_step;
      Put(&cloud.data, o, points[k].x), Put(&cloud.data, o + 4, points[k].y), Put(&cloud.data, o + 8, points[k].z);
      Put(&cloud.data, o + 12, points[k].intensity);
      if (a.time == "velodyne") Put(&cloud.data, o + 16, float(times[k] - reference));
      if (a.time == "ouster" || a.time == "livox") Put(&cloud.data, o + 16, uint32_t(std::max(0LL, std::llround((times[k] - reference) * 1e9))));
      if (a.time == "hesai") Put(&cloud.data, o + 16, times[k] + g_time_base);
    }
    bag.write("/points", stamp, cloud);
  }

  for (const CameraFrame& f : d.camera_frames) {
    const ros::Time stamp = Stamp(f.timestamp + d.rig.cameras[0].time_offset);
    if (a.image == "jpeg" || a.image == "png") {
      sensor_msgs::CompressedImage m;
      m.header.stamp = stamp;
      m.format = a.image == "jpeg" ? "rgb8; jpeg compressed bgr8" : "png";
      const cv::Mat bgr = cv::imread(f.image_path, cv::IMREAD_COLOR);
      cv::imencode(a.image == "jpeg" ? ".jpg" : ".png", bgr, m.data);
      bag.write("/camera/image/compressed", stamp, m);
      continue;
    }
    const ImageRgb8 rgb = ReadImageRgb8(f.image_path);
    sensor_msgs::Image m;
    m.header.stamp = stamp;
    m.width = uint32_t(rgb.width), m.height = uint32_t(rgb.height), m.encoding = a.image;
    const int channels = (a.image == "rgb8" || a.image == "bgr8") ? 3 : 1;
    m.step = m.width * channels;
    m.data.resize(size_t(m.step) * m.height);
    for (int y = 0; y < rgb.height; ++y) {
      for (int x = 0; x < rgb.width; ++x) {
        const uint8_t* p = rgb.At(x, y);
        uint8_t* q = m.data.data() + size_t(y) * m.step + size_t(x) * channels;
        if (a.image == "rgb8") q[0] = p[0], q[1] = p[1], q[2] = p[2];
        if (a.image == "bgr8") q[0] = p[2], q[1] = p[1], q[2] = p[0];
        if (a.image == "mono8") q[0] = uint8_t((p[0] * 77 + p[1] * 150 + p[2] * 29) >> 8);
        // RGGB: even rows R G R G, odd rows G B G B.
        if (a.image == "bayer_rggb8") q[0] = p[(y % 2 == 0) ? (x % 2 == 0 ? 0 : 1) : (x % 2 == 0 ? 1 : 2)];
      }
    }
    bag.write("/camera/image", stamp, m);
    if (a.second_camera_topic) bag.write("/camera2/image", stamp, m);
  }
  bag.close();

  Rig rig = d.rig;
  WriteRigYaml(a.out + ".rig.yaml", rig);
  if (a.pose_frame == "imu") {
    std::ofstream f(a.out + ".rig.yaml", std::ios::app);
    f.precision(17);
    const Eigen::Matrix4d m = lidar_from_imu.ToMatrix4d();
    f << "pose_frame: imu\nlidar_from_imu:\n";
    for (int r = 0; r < 4; ++r) f << "  - [" << m(r, 0) << ", " << m(r, 1) << ", " << m(r, 2) << ", " << m(r, 3) << "]\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--skew" || k == "--second-camera-topic") {
      (k == "--skew" ? a.skew : a.second_camera_topic) = true;
      continue;
    }
    if (i + 1 >= argc) {
      std::cerr << k << " needs a value\n";
      return 2;
    }
    const std::string v = argv[++i];
    if (k == "--dataset") a.dataset = v;
    else if (k == "--out") a.out = v;
    else if (k == "--compression") a.compression = v;
    else if (k == "--lidar") a.lidar = v;
    else if (k == "--time") a.time = v;
    else if (k == "--image") a.image = v;
    else if (k == "--pose") a.pose = v;
    else if (k == "--pose-frame") a.pose_frame = v;
    else if (k == "--frames") a.frames = v;
    else {
      std::cerr << "unknown option " << k << "\n";
      return 2;
    }
  }
  if (a.dataset.empty() || a.out.empty()) {
    std::cerr << "usage: lvba_write_test_bag --dataset DIR --out REC.bag [options]\n";
    return 2;
  }
  try {
    return Main(a);
  } catch (const std::exception& e) {
    std::cerr << "lvba_write_test_bag: " << e.what() << "\n";
    return 1;
  }
}
