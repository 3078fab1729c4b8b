#include "geometry/timed_pose.h"

#include <algorithm>
#include <cstdio>

#include "geometry/twist.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/nearest_in_time.h"
#include "util/text_lines.h"

namespace lvba {

TimedPose ParseTumLine(const std::string& line, const std::string& where) {
  const std::vector<std::string> fields = SplitFields(line);
  if (fields.size() != 8) {
    throw FormatError(where + ": expected 8 fields 't tx ty tz qx qy qz qw', found " +
                      std::to_string(fields.size()));
  }
  double v[8];
  static const char* kNames[8] = {"t", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  for (int i = 0; i < 8; ++i) {
    if (!ParseDouble(fields[i], &v[i])) {
      throw FormatError(where + ": field " + kNames[i] + " is not a finite number: '" + fields[i] +
                        "'");
    }
  }
  const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
  if (q.norm() < 1e-9) throw FormatError(where + ": the quaternion (qx qy qz qw) is zero");
  TimedPose pose;
  pose.timestamp = v[0];
  pose.world_from_sensor = Rigid3d(q, Eigen::Vector3d(v[1], v[2], v[3]));
  return pose;
}

std::string FormatTumLine(const TimedPose& pose) {
  const Eigen::Quaterniond& q = pose.world_from_sensor.rotation;
  const Eigen::Vector3d& t = pose.world_from_sensor.translation;
  char buffer[512];
  std::snprintf(buffer, sizeof(buffer), "%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g",
                pose.timestamp, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  return buffer;
}

std::vector<TimedPose> ReadTumFile(const std::string& path) {
  TextLineReader reader(path);
  std::vector<TimedPose> poses;
  std::string line;
  while (reader.NextDataLine(&line)) {
    poses.push_back(ParseTumLine(line, path + ":" + std::to_string(reader.line_number())));
  }
  return poses;
}

void WriteTumFile(const std::string& path, const std::vector<TimedPose>& poses) {
  AtomicFile file(path, /*binary=*/false);
  file.stream() << "# timestamp tx ty tz qx qy qz qw (world_from_sensor)\n";
  for (const TimedPose& pose : poses) file.stream() << FormatTumLine(pose) << "\n";
  file.Commit();
}

size_t NearestPoseIndex(const std::vector<TimedPose>& sorted_poses, double timestamp) {
  return NearestInTime(sorted_poses, timestamp, [](const TimedPose& p) { return p.timestamp; });
}

Rigid3d InterpolatePose(const std::vector<TimedPose>& sorted_poses, double timestamp) {
  if (sorted_poses.size() == 1) return sorted_poses.front().world_from_sensor;
  auto it = std::lower_bound(
      sorted_poses.begin(), sorted_poses.end(), timestamp,
      [](const TimedPose& pose, double t) { return pose.timestamp < t; });
  // Outside the covered interval the end segment's motion is continued: a camera frame a few ms
  // after the last LiDAR frame is common (the camera fires inside the sweep), and holding the
  // last pose there puts a moving camera centimetres behind (10 cm at 5 m/s, 20 ms).
  it = std::clamp(it, sorted_poses.begin() + 1, sorted_poses.end() - 1);
  const TimedPose& b = *it;
  const TimedPose& a = *(it - 1);
  const double span = b.timestamp - a.timestamp;
  const double s = span > 0 ? (timestamp - a.timestamp) / span : 0.0;
  // At most one segment's length beyond the ends: farther out constant velocity is a guess.
  return InterpolateConstantTwist(a.world_from_sensor, b.world_from_sensor, std::clamp(s, -1.0, 2.0));
}

std::vector<TimedPose> ReadTumFileWithCount(const std::string& path, size_t expected, const std::string& of_what) {
  std::vector<TimedPose> poses = ReadTumFile(path);
  if (poses.size() != expected) {
    throw FormatError(path + ": has " + std::to_string(poses.size()) + " poses but there are " +
                      std::to_string(expected) + " " + of_what);
  }
  return poses;
}

void CheckTimestampsIncrease(const std::vector<TimedPose>& poses, const std::string& path) {
  for (size_t i = 1; i < poses.size(); ++i) {
    if (!(poses[i].timestamp > poses[i - 1].timestamp)) {
      throw FormatError(path + ": timestamps must increase strictly; pose " + std::to_string(i + 1) +
                        " (t=" + std::to_string(poses[i].timestamp) + ") does not come after pose " +
                        std::to_string(i) + " (t=" + std::to_string(poses[i - 1].timestamp) + ")");
    }
  }
}

std::vector<Rigid3d> PosesAtTimes(const std::string& tum_path, const std::vector<double>& times, const std::string& what) {
  const std::vector<TimedPose> poses = ReadTumFile(tum_path);
  if (poses.empty()) throw FormatError(tum_path + ": no poses");
  std::vector<Rigid3d> out;
  for (size_t i = 0; i < times.size(); ++i) {
    const TimedPose& p = poses[NearestPoseIndex(poses, times[i])];
    if (std::abs(p.timestamp - times[i]) > 1e-3) {
      throw FormatError(tum_path + ": no pose within 1 ms of " + what + " " + std::to_string(i) + " (t=" +
                        std::to_string(times[i]) + ")");
    }
    out.push_back(p.world_from_sensor);
  }
  return out;
}

}  // namespace lvba
