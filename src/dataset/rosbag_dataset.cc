#include "dataset/rosbag_dataset.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>

#include "dataset/folder_format.h"
#include "dataset/ros_image.h"
#include "dataset/ros_message_definition.h"
#include "dataset/ros_point_cloud.h"
#include "geometry/timed_pose.h"
#include "lidar/scan_io.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/hash.h"
#include "util/progress.h"
#include "util/readable_file.h"
#include "util/termination.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;

// Bumped whenever what is written to the cache changes meaning.
constexpr const char* kCacheVersion = "lvba-rosbag-cache 1";

const std::set<std::string> kLidarTypes = {"sensor_msgs/PointCloud2", "livox_ros_driver/CustomMsg",
                                           "livox_ros_driver2/CustomMsg"};
const std::set<std::string> kImageTypes = {"sensor_msgs/Image", "sensor_msgs/CompressedImage"};
const std::set<std::string> kPoseTypes = {"nav_msgs/Odometry", "geometry_msgs/PoseStamped"};

void OpenBag(const std::string& path, rosbag::Bag* bag) {
  RequireReadableFile(path, "the bag");
  try {
    bag->open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    throw FormatError(path + ": the bag has no index (a recording cut short?); run `rosbag reindex " + path +
                      "` and try again");
  } catch (const rosbag::BagException& e) {
    throw FormatError(path + ": not a readable ROS1 bag (format 2.0): " + e.what() +
                      " (if the recording was cut short, `rosbag reindex` may repair it)");
  }
}

std::string TopicList(const std::vector<BagTopic>& topics) {
  std::string list;
  for (const BagTopic& t : topics) list += (list.empty() ? "" : ", ") + t.topic + " (" + t.type + ")";
  return list.empty() ? "none" : list;
}

// The topic for `what`: the one asked for (which must exist with one of `types`) or the only one
// of those types.
BagTopic ResolveTopic(const std::string& bag_path, const std::vector<BagTopic>& topics, const std::string& requested,
                      const std::set<std::string>& types, const std::string& what, const std::string& option) {
  std::vector<BagTopic> candidates;
  for (const BagTopic& t : topics) {
    if (!requested.empty() && t.topic == requested) {
      if (!types.count(t.type)) {
        std::string expected;
        for (const std::string& type : types) expected += (expected.empty() ? "" : " or ") + type;
        throw FormatError(bag_path + ": " + option + " " + requested + " has type " + t.type + ", expected " + expected);
      }
      return t;
    }
    if (types.count(t.type)) candidates.push_back(t);
  }
  if (!requested.empty()) {
    throw FormatError(bag_path + ": no topic " + requested + " (" + option + "); the bag has " + TopicList(topics));
  }
  if (candidates.size() == 1) return candidates[0];
  if (candidates.empty()) {
    throw FormatError(bag_path + ": no " + what + " topic; the bag has " + TopicList(topics));
  }
  throw FormatError(bag_path + ": several " + what + " topics (" + TopicList(candidates) + "); choose one with " + option);
}

std::vector<uint8_t> Serialised(const rosbag::MessageInstance& m) {
  std::vector<uint8_t> bytes(m.size());
  ros::serialization::OStream stream(bytes.data(), uint32_t(bytes.size()));
  m.write(stream);
  return bytes;
}

Rigid3d PoseOf(const geometry_msgs::Pose& pose) {
  Eigen::Quaterniond q(pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z);
  return Rigid3d(q.normalized(), Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z));
}

std::string StampName(const ros::Time& stamp) {
  char text[32];
  std::snprintf(text, sizeof(text), "%u.%09u", stamp.sec, stamp.nsec);
  return text;
}

std::string TimeFieldMeaning(const std::string& field) {
  if (field == "time") return "`time` in seconds after the stamp";
  if (field == "timestamp") return "`timestamp` in absolute seconds";
  return "`" + field + "` in nanoseconds after the stamp";
}

std::string StampText(double t) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(6) << t;
  return s.str();
}

std::string FileStamp(const std::string& path) {
  if (path.empty()) return "-";
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto time = fs::last_write_time(path, ec).time_since_epoch().count();
  return fs::absolute(path).lexically_normal().string() + " " + std::to_string(size) + " " + std::to_string(time);
}

std::string FileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json PoseJson(const Rigid3d& pose) {
  const Eigen::Quaterniond& q = pose.rotation;
  return {q.w(), q.x(), q.y(), q.z(), pose.translation.x(), pose.translation.y(), pose.translation.z()};
}

Rigid3d PoseFromJson(const nlohmann::json& j) {
  return Rigid3d(Eigen::Quaterniond(j[0], j[1], j[2], j[3]), Eigen::Vector3d(j[4], j[5], j[6]));
}

// The world_from_lidar trajectory as it arrives, and what may be asked of it.
class PoseTrack {
 public:
  PoseTrack(std::string source, double max_gap) : source_(std::move(source)), max_gap_(max_gap) {}

  void Add(double t, const Rigid3d& world_from_lidar) {
    if (!poses_.empty() && t <= poses_.back().timestamp) {
      if (t == poses_.back().timestamp) return;  // a repeated message
      throw FormatError(source_ + ": pose stamps go back in time at " + StampText(t) + " (after " +
                        StampText(poses_.back().timestamp) + ")");
    }
    poses_.push_back({t, world_from_lidar});
  }
  bool Reaches(double t) const { return !poses_.empty() && poses_.back().timestamp >= t; }
  bool Covers(double t) const { return !poses_.empty() && poses_.front().timestamp <= t && Reaches(t); }
  // Throws when t falls in a hole of the pose stream (`what` names the frame).
  void CheckNoGap(double t, const std::string& what) const {
    auto after = std::lower_bound(poses_.begin(), poses_.end(), t,
                                  [](const TimedPose& p, double time) { return p.timestamp < time; });
    if (after == poses_.begin() || after == poses_.end()) return;
    const double gap = after->timestamp - (after - 1)->timestamp;
    if (gap > max_gap_) {
      throw FormatError(source_ + ": no pose near " + what + " at " + StampText(t) + ": the poses jump from " +
                        StampText((after - 1)->timestamp) + " to " + StampText(after->timestamp) + " (" +
                        StampText(gap) + " s, more than " + StampText(max_gap_) + " s)");
    }
  }
  Rigid3d At(double t) const { return InterpolatePose(poses_, t); }
  bool Empty() const { return poses_.empty(); }
  double Front() const { return poses_.front().timestamp; }
  double Back() const { return poses_.back().timestamp; }

 private:
  std::string source_;
  double max_gap_;
  std::vector<TimedPose> poses_;
};

// Moves every point to the sensor pose at the sweep's stamp, along the trajectory.
Scan DeskewAlongTrack(const DecodedSweep& sweep, const PoseTrack& track) {
  if (sweep.times.empty()) return sweep.points;
  const Rigid3d ref_from_world = track.At(sweep.stamp).Inverse();
  Scan out(sweep.points.size());
  double last_time = std::numeric_limits<double>::quiet_NaN();
  Rigid3d ref_from_point;
  for (size_t i = 0; i < sweep.points.size(); ++i) {
    if (sweep.times[i] != last_time) {
      last_time = sweep.times[i];
      ref_from_point = ref_from_world * track.At(last_time);
    }
    const Eigen::Vector3d p = ref_from_point * sweep.points[i].Position();
    out[i] = {float(p.x()), float(p.y()), float(p.z()), sweep.points[i].intensity};
  }
  return out;
}

struct PendingImage {
  ros::Time stamp;
  size_t index = 0;  // among the image topic's messages
  sensor_msgs::Image::ConstPtr raw;
  sensor_msgs::CompressedImage::ConstPtr compressed;
};

struct PendingScan {
  DecodedSweep sweep;
  double first_time = 0, last_time = 0;
};

struct DecodedScan {
  double stamp;
  Scan points;
};

// One pass over the bag, selecting and unpacking frames into `dir`.
class BagUnpacker {
 public:
  BagUnpacker(const std::string& bag_path, const DatasetLoadOptions& options, const RigWithPoseFrame& rig,
              const std::string& dir, Dataset* dataset)
      : bag_path_(bag_path), options_(options), rig_(rig), dir_(dir), dataset_(dataset),
        track_(options.initial_poses.empty() ? bag_path : options.initial_poses, options.rosbag.max_pose_gap) {
    if (!options.image_list.empty()) listed_ = ReadImageList(options.image_list);
    body_from_lidar_ = rig.poses_are_imu ? rig.lidar_from_imu.Inverse() : Rigid3d();
  }

  void Run(rosbag::Bag* bag, const BagTopic& lidar, const BagTopic& image, const BagTopic* pose) {
    lidar_topic_ = lidar.topic, image_topic_ = image.topic;
    if (!options_.initial_poses.empty()) {
      for (const TimedPose& p : ReadTumFile(options_.initial_poses)) track_.Add(p.timestamp, p.world_from_sensor * body_from_lidar_);
    }
    std::vector<std::string> topics = {lidar.topic, image.topic};
    if (pose) topics.push_back(pose->topic);
    rosbag::View view(*bag, rosbag::TopicQuery(topics));
    Progress progress("rosbag " + fs::path(bag_path_).filename().string(), view.size());
    for (const rosbag::MessageInstance& m : view) {
      progress.Tick();
      if (pose && m.getTopic() == pose->topic) {
        AddPose(m);
      } else if (m.getTopic() == image.topic) {
        AddImage(m);
      } else {
        AddScan(m, lidar.type);
      }
      Process();
      if (Complete()) break;
    }
    ended_ = true;
    Process();
    Finish();
  }

 private:
  std::string Where(const std::string& topic, double stamp) const {
    return bag_path_ + ": " + topic + " at " + StampText(stamp);
  }

  void AddPose(const rosbag::MessageInstance& m) {
    if (auto odom = m.instantiate<nav_msgs::Odometry>()) {
      track_.Add(odom->header.stamp.toSec(), PoseOf(odom->pose.pose) * body_from_lidar_);
    } else if (auto stamped = m.instantiate<geometry_msgs::PoseStamped>()) {
      track_.Add(stamped->header.stamp.toSec(), PoseOf(stamped->pose) * body_from_lidar_);
    } else {
      throw FormatError(bag_path_ + ": " + m.getTopic() + " holds " + m.getDataType() + " messages whose MD5 " +
                        m.getMD5Sum() + " is not nav_msgs/Odometry's or geometry_msgs/PoseStamped's");
    }
  }

  void AddImage(const rosbag::MessageInstance& m) {
    PendingImage image;
    image.index = num_images_seen_++;
    const bool in_range = int(image.index) >= options_.first_frame &&
                          (options_.last_frame < 0 || int(image.index) < options_.last_frame);
    if (!in_range) return;  // not even deserialised
    if ((image.raw = m.instantiate<sensor_msgs::Image>())) {
      image.stamp = image.raw->header.stamp;
    } else if ((image.compressed = m.instantiate<sensor_msgs::CompressedImage>())) {
      image.stamp = image.compressed->header.stamp;
    } else {
      throw FormatError(bag_path_ + ": " + m.getTopic() + " holds " + m.getDataType() + " messages of an unknown MD5 " +
                        m.getMD5Sum());
    }
    if (listed_.empty() || listed_.count(ImageName(image))) pending_images_.push_back(std::move(image));
  }

  void AddScan(const rosbag::MessageInstance& m, const std::string& type) {
    PendingScan scan;
    if (type == "sensor_msgs/PointCloud2") {
      const auto cloud = m.instantiate<sensor_msgs::PointCloud2>();
      if (!cloud) throw FormatError(bag_path_ + ": " + m.getTopic() + " holds PointCloud2 messages of an unknown MD5");
      PointCloud2View view;
      view.stamp = cloud->header.stamp.toSec();
      for (const sensor_msgs::PointField& f : cloud->fields) view.fields.push_back({f.name, f.offset, f.datatype, f.count});
      view.point_step = cloud->point_step;
      view.num_points = cloud->width * cloud->height;
      view.row_step = cloud->row_step;
      view.width = cloud->width;
      view.is_bigendian = cloud->is_bigendian;
      view.data = cloud->data.data();
      view.size = cloud->data.size();
      scan.sweep = DecodePointCloud2(view, Where(m.getTopic(), view.stamp));
    } else {
      if (!livox_) livox_ = std::make_unique<RosMessageDefinition>(type, m.getMessageDefinition());
      const std::vector<uint8_t> bytes = Serialised(m);
      scan.sweep = DecodeLivoxCustomMsg(livox_->Decode(bytes.data(), bytes.size()), bag_path_ + ": " + m.getTopic());
    }
    dropped_points_ += scan.sweep.dropped;
    if (scan.sweep.points.empty()) {
      warnings_empty_scans_++;
      return;
    }
    scan.first_time = scan.last_time = scan.sweep.stamp;
    for (double t : scan.sweep.times) {
      scan.first_time = std::min(scan.first_time, t);
      scan.last_time = std::max(scan.last_time, t);
    }
    // A sweep lasts a fraction of a second: times further than 1 s from the stamp are a unit or
    // convention the driver does not use as documented (relative `timestamp`, seconds in `t`).
    if (scan.first_time < scan.sweep.stamp - 1.0 || scan.last_time > scan.sweep.stamp + 1.0) {
      throw FormatError(Where(m.getTopic(), scan.sweep.stamp) + ": per-point " + scan.sweep.time_field + " gives times from " +
                        StampText(scan.first_time) + " to " + StampText(scan.last_time) +
                        " s, not within 1 s of the header stamp (expected " + TimeFieldMeaning(scan.sweep.time_field) + ")");
    }
    pending_scans_.push_back(std::move(scan));
  }

  std::string ImageName(const PendingImage& image) const {
    std::string ext = ".png";
    if (image.compressed) ext = CompressedImageExtension(image.compressed->format, Where(image_topic_, image.stamp.toSec()));
    return StampName(image.stamp) + ext;
  }

  void Process() {
    // Images first: a scan is ready no earlier than the images before it in time.
    while (!pending_images_.empty()) {
      PendingImage& image = pending_images_.front();
      const double t = image.stamp.toSec() - rig_.rig.cameras[0].time_offset;
      if (!ended_ && !track_.Reaches(t)) break;
      DecideImage(image, t);
      pending_images_.pop_front();
    }
    while (!pending_scans_.empty()) {
      PendingScan& scan = pending_scans_.front();
      if (!ended_ && !track_.Reaches(scan.last_time)) break;
      DecideScan(scan);
      pending_scans_.pop_front();
    }
  }

  void DecideImage(const PendingImage& image, double t) {
    if (!track_.Covers(t)) {
      if (uncovered_images_++ == 0) first_uncovered_image_ = t;
      return;
    }
    const std::string where = Where(image_topic_, image.stamp.toSec());
    track_.CheckNoGap(t, "the image");
    const Rigid3d world_from_cam = track_.At(t) * rig_.rig.cameras[0].lidar_from_cam;
    const std::vector<CameraFrame>& kept = dataset_->camera_frames;
    if (options_.select_keyframes && !kept.empty() && !IsNewKeyframe(options_, kept.back().world_from_cam, world_from_cam)) {
      return;
    }
    CameraFrame frame;
    frame.timestamp = t;
    frame.name = ImageName(image);
    if (!names_.insert(frame.name).second) throw FormatError(where + ": a second image with the same stamp");
    frame.image_path = dir_ + "/images/" + frame.name;
    frame.world_from_cam = world_from_cam;
    if (image.raw) {
      const sensor_msgs::Image& m = *image.raw;
      WriteRawRosImage({m.encoding, m.width, m.height, m.step, m.is_bigendian != 0, m.data.data(), m.data.size()},
                       frame.image_path, where);
    } else {
      AtomicFile file(frame.image_path);
      file.stream().write(reinterpret_cast<const char*>(image.compressed->data.data()),
                          std::streamsize(image.compressed->data.size()));
      file.Commit();
    }
    listed_found_.insert(frame.name);
    dataset_->camera_frames.push_back(frame);
    if (dataset_->camera_frames.size() == 1) {
      for (DecodedScan& before : scans_before_first_camera_) WriteScan(before);
      scans_before_first_camera_.clear();
    }
  }

  void DecideScan(const PendingScan& scan) {
    if (!track_.Covers(scan.first_time) || !track_.Covers(scan.last_time)) {
      if (uncovered_scans_++ == 0) first_uncovered_scan_ = scan.sweep.stamp;
      return;
    }
    for (double t : {scan.first_time, scan.sweep.stamp, scan.last_time}) track_.CheckNoGap(t, "the scan");
    if (scan.sweep.time_field.empty()) ++scans_without_times_;
    DecodedScan decoded{scan.sweep.stamp, DeskewAlongTrack(scan.sweep, track_)};
    if (dataset_->camera_frames.empty()) {
      // Until the first camera is kept, hold the last few: the nearest to it may come before it.
      scans_before_first_camera_.push_back(std::move(decoded));
      if (scans_before_first_camera_.size() > 3) scans_before_first_camera_.pop_front();
      return;
    }
    if (SelectionComplete() && last_scan_time_ >= dataset_->camera_frames.back().timestamp) return;
    WriteScan(decoded);
  }

  void WriteScan(const DecodedScan& scan) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06zu.bin", dataset_->lidar_frames.size());
    LidarFrame frame;
    frame.timestamp = scan.stamp;
    frame.world_from_lidar = track_.At(scan.stamp);
    frame.scan_path = dir_ + "/scans/" + name;
    WriteScanBin(frame.scan_path, scan.points);
    dataset_->lidar_frames.push_back(frame);
    last_scan_time_ = scan.stamp;
  }

  // Every image that can be kept has been decided.
  bool SelectionComplete() const {
    if (!pending_images_.empty()) return false;
    if (!listed_.empty() && listed_found_.size() == listed_.size()) return true;
    return options_.last_frame >= 0 && int(num_images_seen_) >= options_.last_frame;
  }

  // Nothing the bag still holds can change the result: stop reading it.
  bool Complete() const {
    return SelectionComplete() && !dataset_->camera_frames.empty() && !dataset_->lidar_frames.empty() &&
           last_scan_time_ >= dataset_->camera_frames.back().timestamp;
  }

  void Finish() {
    const std::string source = options_.initial_poses.empty() ? "the pose topic" : options_.initial_poses;
    if (dataset_->camera_frames.empty()) {
      std::string span = track_.Empty() ? "no poses" : "poses from " + StampText(track_.Front()) + " to " + StampText(track_.Back());
      throw FormatError(bag_path_ + ": no selected image of " + image_topic_ + " lies within " + source + " (" + span +
                        (uncovered_images_ ? "; the first image is at " + StampText(first_uncovered_image_) : "") + ")");
    }
    if (dataset_->lidar_frames.empty()) {
      throw FormatError(bag_path_ + ": no scan of " + lidar_topic_ + " lies within " + source +
                        (uncovered_scans_ ? " (the first scan is at " + StampText(first_uncovered_scan_) + ")" : ""));
    }
    for (const std::string& name : listed_) {
      if (!listed_found_.count(name)) {
        throw FormatError(options_.image_list + ": image " + name + " is not among the images of " + bag_path_ + " (" +
                          image_topic_ + ") that lie within " + source);
      }
    }
    std::vector<std::string>& w = dataset_->warnings;
    if (uncovered_images_) {
      w.push_back(bag_path_ + ": " + std::to_string(uncovered_images_) + " images outside the poses' time span skipped (first at " +
                  StampText(first_uncovered_image_) + ")");
    }
    if (uncovered_scans_) {
      w.push_back(bag_path_ + ": " + std::to_string(uncovered_scans_) + " scans outside the poses' time span skipped (first at " +
                  StampText(first_uncovered_scan_) + ")");
    }
    if (scans_without_times_) {
      w.push_back(bag_path_ + ": " + lidar_topic_ + " has no per-point time field (time, t, offset_time, timestamp); scans used without motion compensation");
    }
    if (warnings_empty_scans_) w.push_back(bag_path_ + ": " + std::to_string(warnings_empty_scans_) + " empty scans skipped");
    if (dropped_points_) w.push_back(bag_path_ + ": " + std::to_string(dropped_points_) + " NaN or zero points dropped");
  }

  const std::string bag_path_;
  const DatasetLoadOptions& options_;
  const RigWithPoseFrame& rig_;
  const std::string dir_;
  Dataset* dataset_;
  PoseTrack track_;
  Rigid3d body_from_lidar_;
  std::string lidar_topic_, image_topic_;
  std::unique_ptr<RosMessageDefinition> livox_;
  std::set<std::string> listed_, listed_found_, names_;
  std::deque<PendingImage> pending_images_;
  std::deque<PendingScan> pending_scans_;
  std::deque<DecodedScan> scans_before_first_camera_;
  size_t num_images_seen_ = 0;
  bool ended_ = false;
  double last_scan_time_ = -std::numeric_limits<double>::infinity();
  size_t uncovered_images_ = 0, uncovered_scans_ = 0, scans_without_times_ = 0, warnings_empty_scans_ = 0;
  size_t dropped_points_ = 0;
  double first_uncovered_image_ = 0, first_uncovered_scan_ = 0;
};

void WriteIndex(const std::string& path, const std::string& key, const Dataset& dataset) {
  nlohmann::json j;
  j["key"] = key;
  j["warnings"] = dataset.warnings;
  for (const LidarFrame& f : dataset.lidar_frames) {
    j["lidar"].push_back({{"t", f.timestamp},
                          {"pose", PoseJson(f.world_from_lidar)},
                          {"scan", fs::path(f.scan_path).filename().string()},
                          {"keyframe", f.keyframe}});
  }
  for (const CameraFrame& f : dataset.camera_frames) {
    j["camera"].push_back({{"t", f.timestamp}, {"name", f.name}, {"pose", PoseJson(f.world_from_cam)}});
  }
  AtomicFile file(path, false);
  file.stream() << std::setprecision(17) << j.dump(1) << "\n";
  file.Commit();
}

// The cached frames when `dir` holds a complete unpacking for `key` (else `dataset` is unchanged).
bool ReadIndex(const std::string& dir, const std::string& key, Dataset* dataset) {
  const std::string path = dir + "/dataset.json";
  if (!fs::is_regular_file(path)) return false;
  Dataset cached;
  try {
    const nlohmann::json j = nlohmann::json::parse(FileText(path));
    if (j.at("key") != key) return false;
    for (const auto& w : j.at("warnings")) cached.warnings.push_back(w);
    for (const auto& f : j.at("lidar")) {
      LidarFrame frame;
      frame.timestamp = f.at("t");
      frame.world_from_lidar = PoseFromJson(f.at("pose"));
      frame.scan_path = dir + "/scans/" + f.at("scan").get<std::string>();
      frame.keyframe = f.at("keyframe");
      if (!fs::is_regular_file(frame.scan_path)) return false;
      cached.lidar_frames.push_back(frame);
    }
    for (const auto& f : j.at("camera")) {
      CameraFrame frame;
      frame.timestamp = f.at("t");
      frame.name = f.at("name");
      frame.world_from_cam = PoseFromJson(f.at("pose"));
      frame.image_path = dir + "/images/" + frame.name;
      if (!fs::is_regular_file(frame.image_path)) return false;
      cached.camera_frames.push_back(frame);
    }
  } catch (const nlohmann::json::exception&) {
    return false;
  }
  dataset->lidar_frames = std::move(cached.lidar_frames);
  dataset->camera_frames = std::move(cached.camera_frames);
  dataset->warnings.insert(dataset->warnings.end(), cached.warnings.begin(), cached.warnings.end());
  return true;
}

}  // namespace

std::vector<BagTopic> ListBagTopics(const std::string& bag_path) {
  rosbag::Bag bag;
  OpenBag(bag_path, &bag);
  rosbag::View all(bag);
  std::map<std::string, BagTopic> topics;
  for (const rosbag::ConnectionInfo* c : all.getConnections()) {
    BagTopic& t = topics[c->topic];
    t.topic = c->topic;
    t.type = c->datatype;
  }
  for (auto& [name, topic] : topics) {
    rosbag::View view(bag, rosbag::TopicQuery(name));
    topic.count = view.size();
    if (topic.count) topic.first_time = view.getBeginTime().toSec(), topic.last_time = view.getEndTime().toSec();
  }
  std::vector<BagTopic> list;
  for (auto& [name, topic] : topics) list.push_back(topic);
  return list;
}

namespace {

// An exclusive flock(2) on `path` (created if missing) for the object's lifetime. The lock file
// itself stays: removing it would let two runs lock two different files of the same name.
class CacheLock {
 public:
  explicit CacheLock(const std::string& path) : fd_(::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ < 0) throw IoError(path + ": cannot create the bag cache's lock file (" + std::strerror(errno) + ")");
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno == EINTR) continue;
      const std::string reason = std::strerror(errno);
      ::close(fd_);
      throw IoError(path + ": cannot lock the bag cache (" + reason + ")");
    }
  }
  ~CacheLock() { ::close(fd_); }
  CacheLock(const CacheLock&) = delete;
  CacheLock& operator=(const CacheLock&) = delete;

 private:
  int fd_;
};

}  // namespace

Dataset ReadRosbag(const std::string& bag_path, const DatasetLoadOptions& options) {
  const RosbagOptions& ros = options.rosbag;
  const std::string rig_path = ros.rig_path.empty() ? (fs::path(bag_path).parent_path() / "rig.yaml").string() : ros.rig_path;
  if (!fs::is_regular_file(rig_path)) {
    throw IoError(rig_path + ": rig file not found (rosbag input needs --rig rig.yaml: camera, lidar_from_cam, "
                             "time_offset; docs/inputs.md)");
  }
  const RigWithPoseFrame rig = ReadRigYamlWithPoseFrame(rig_path);
  if (rig.rig.cameras.size() > 1) {
    throw FormatError(rig_path + ": lists " + std::to_string(rig.rig.cameras.size()) +
                      " cameras, but a bag is read with one image topic (--image-topic): give it one camera");
  }
  rosbag::Bag bag;
  OpenBag(bag_path, &bag);
  std::vector<BagTopic> topics;
  {
    rosbag::View all(bag);
    std::map<std::string, std::string> types;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) types[c->topic] = c->datatype;
    for (const auto& [topic, type] : types) topics.push_back({topic, type});
  }
  const BagTopic lidar = ResolveTopic(bag_path, topics, ros.lidar_topic, kLidarTypes, "LiDAR (PointCloud2 or livox CustomMsg)", "--lidar-topic");
  const BagTopic image = ResolveTopic(bag_path, topics, ros.image_topic, kImageTypes, "image (Image or CompressedImage)", "--image-topic");
  std::optional<BagTopic> pose;
  if (options.initial_poses.empty()) {
    pose = ResolveTopic(bag_path, topics, ros.pose_topic, kPoseTypes, "pose (Odometry or PoseStamped)", "--pose-topic");
  }

  Dataset dataset;
  dataset.root = bag_path;
  dataset.format = "rosbag";
  dataset.rig = rig.rig;
  dataset.outside_files.push_back(rig_path);

  // Everything that changes what is unpacked goes into the key.
  std::ostringstream key;
  key << std::setprecision(17) << kCacheVersion << "\nbag " << FileStamp(bag_path) << "\nrig " << FileText(rig_path)
      << "\ntopics " << lidar.topic << " " << image.topic << " " << (pose ? pose->topic : "-") << "\nposes "
      << FileStamp(options.initial_poses) << "\nframes " << options.first_frame << " " << options.last_frame << "\nimages "
      << FileStamp(options.image_list) << "\nkeyframes " << options.select_keyframes << " " << options.keyframe_distance
      << " " << options.keyframe_rotation_deg << "\nmax_pose_gap " << ros.max_pose_gap << "\n";
  const std::string cache_root = ros.cache_dir.empty() ? bag_path + ".lvba" : ros.cache_dir;
  const std::string dir = cache_root + "/" + Fnv1a64Hex(key.str());
  if (ReadIndex(dir, key.str(), &dataset)) return dataset;

  // Unpack into a private folder, then rename it into place: an interrupted or concurrent run never
  // leaves or reads a half-written cache.
  const std::string temp = dir + ".tmp-" + std::to_string(::getpid());
  // Removed by a SIGTERM or Ctrl-C too (util/termination.h), and unregistered once renamed or gone.
  RegisterTemporary(temp);
  struct Unregister {
    const std::string& path;
    ~Unregister() { UnregisterTemporary(path); }
  } unregister{temp};
  std::error_code ec;
  fs::remove_all(temp, ec);
  fs::create_directories(temp + "/scans", ec);
  if (!ec) fs::create_directories(temp + "/images", ec);
  if (ec) throw IoError(temp + ": cannot create the bag cache folder (" + ec.message() + "; choose one with --bag-cache)");
  try {
    BagUnpacker unpacker(bag_path, options, rig, temp, &dataset);
    unpacker.Run(&bag, lidar, image, pose ? &*pose : nullptr);
    SelectLidarFrames(&dataset);
    WriteIndex(temp + "/dataset.json", key.str(), dataset);
  } catch (...) {
    fs::remove_all(temp, ec);
    fs::remove(cache_root, ec);  // only when empty: nothing of a failed run stays behind
    throw;
  }
  {
    // Another run may have unpacked the same frames meanwhile: use theirs. Otherwise `dir` holds at
    // most a stale unpacking (it failed ReadIndex above) and is replaced. The check and the swap
    // hold a lock: without it a run could remove, as stale, a cache another run had just renamed
    // into place (and was reading from).
    const CacheLock lock(dir + ".lock");
    Dataset theirs = dataset;
    theirs.warnings.clear();
    if (ReadIndex(dir, key.str(), &theirs)) {
      fs::remove_all(temp, ec);
      return theirs;
    }
    fs::remove_all(dir, ec);
    fs::rename(temp, dir, ec);
    if (ec) {
      fs::remove_all(temp, ec);
      throw IoError(dir + ": cannot move the unpacked bag frames into place (" + ec.message() + ")");
    }
  }
  // The frames now live in `dir`.
  for (LidarFrame& f : dataset.lidar_frames) f.scan_path = dir + "/scans/" + fs::path(f.scan_path).filename().string();
  for (CameraFrame& f : dataset.camera_frames) f.image_path = dir + "/images/" + f.name;
  return dataset;
}

}  // namespace lvba
