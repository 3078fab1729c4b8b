#pragma once
// Time-stamped world_from_sensor transforms, TUM trajectory files and interpolation at a time.
// TUM lines are "t tx ty tz qx qy qz qw" (quaternion w last), holding world_from_sensor.

#include <string>
#include <vector>

#include "geometry/rigid3.h"

namespace lvba {

struct TimedPose {
  double timestamp = 0.0;
  Rigid3d world_from_sensor;
};

// Parses one TUM line; `where` ("file:line") prefixes the error. Throws FormatError on a wrong
// field count, a non-number, NaN/inf, or a zero quaternion. The quaternion is normalised.
TimedPose ParseTumLine(const std::string& line, const std::string& where);
// 17 significant digits, so write -> read is exact.
std::string FormatTumLine(const TimedPose& pose);

// Reads a TUM file, skipping '#' comments and blank lines. Throws IoError / FormatError.
std::vector<TimedPose> ReadTumFile(const std::string& path);
// ReadTumFile that also demands `expected` poses ("... but there are N <of_what>").
std::vector<TimedPose> ReadTumFileWithCount(const std::string& path, size_t expected, const std::string& of_what);
// The poses of a TUM file at the given times, each within 1 ms of a line; throws FormatError
// naming the file and the first `what` (e.g. "LiDAR frame") without one.
std::vector<Rigid3d> PosesAtTimes(const std::string& tum_path, const std::vector<double>& times, const std::string& what);
// Throws FormatError naming the file and the first pose whose time does not increase.
void CheckTimestampsIncrease(const std::vector<TimedPose>& poses, const std::string& path);
// Written atomically (temporary file, then rename).
void WriteTumFile(const std::string& path, const std::vector<TimedPose>& poses);

// Index of the pose nearest in time in a time-sorted trajectory (must be non-empty).
size_t NearestPoseIndex(const std::vector<TimedPose>& sorted_poses, double timestamp);

// world_from_sensor at `timestamp` on the constant-velocity screw between the two bracketing
// poses of a time-sorted trajectory (geometry/twist.h: on a turn, slerp/lerp would cut the
// arc's chord). Outside the covered interval the first/last segment's motion is continued for
// up to that segment's duration, then held.
Rigid3d InterpolatePose(const std::vector<TimedPose>& sorted_poses, double timestamp);

}  // namespace lvba
