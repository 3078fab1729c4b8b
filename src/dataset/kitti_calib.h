#pragma once
// KITTI calibration text files: "key: v1 v2 ..." lines (calib_cam_to_cam.txt, calib_velo_to_cam.txt,
// calib_imu_to_velo.txt, and the odometry calib.txt, which uses the same layout).

#include <map>
#include <string>
#include <vector>

#include "geometry/rigid3.h"

namespace lvba {

class KittiCalibFile {
 public:
  // Throws IoError / FormatError naming the file.
  explicit KittiCalibFile(std::string path);
  // The numbers of `key`, checked to be exactly `count` of them. Throws FormatError naming key and file.
  std::vector<double> Get(const std::string& key, size_t count) const;
  // x_to = to_from_from * x_from, from "R" (9) and "T" (3) keys, or a 12-number 3x4 key.
  Rigid3d RigidFromRT(const std::string& r_key, const std::string& t_key) const;
  Rigid3d RigidFrom3x4(const std::string& key) const;

 private:
  std::string path_;
  struct Entry {
    long line = 0;
    std::vector<double> numbers;  // empty when a field is not a finite number
    std::string bad_field;        // the first such field ("09-Jan-2012" of calib_time, a "nan")
  };
  std::map<std::string, Entry> values_;
};

// The rectified-camera projection P = K [I | b] split into K (fx, fy, cx, cy) and the offset b of
// this camera from rectified camera 0, x_camN = x_cam0 + b.
struct RectifiedProjection {
  double fx, fy, cx, cy;
  Eigen::Vector3d offset_from_cam0;
};
RectifiedProjection SplitProjection(const std::vector<double>& p3x4);

}  // namespace lvba
