#include "dataset/kitti_calib.h"

#include "util/error.h"
#include "util/text_lines.h"

namespace lvba {

KittiCalibFile::KittiCalibFile(std::string path) : path_(std::move(path)) {
  TextLineReader reader(path_);
  std::string line;
  while (reader.NextDataLine(&line)) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) reader.Fail("expected 'key: values'");
    Entry entry{reader.line_number(), {}, ""};
    for (const std::string& field : SplitFields(line.substr(colon + 1))) {
      double v;
      if (!ParseDouble(field, &v)) {
        entry.numbers.clear();  // non-numeric entries (calib_time) are kept empty
        entry.bad_field = field;
        break;
      }
      entry.numbers.push_back(v);
    }
    values_[Trim(line.substr(0, colon))] = entry;
  }
}

std::vector<double> KittiCalibFile::Get(const std::string& key, size_t count) const {
  auto it = values_.find(key);
  if (it == values_.end()) throw FormatError(path_ + ": missing key '" + key + "'");
  const Entry& e = it->second;
  if (!e.bad_field.empty()) {
    throw FormatError(WhereInFile(path_, e.line, "'" + key + "' needs " + std::to_string(count) + " finite numbers, found '" +
                                                     e.bad_field + "'"));
  }
  if (e.numbers.size() != count) {
    throw FormatError(WhereInFile(path_, e.line, "'" + key + "' needs " + std::to_string(count) + " numbers, found " +
                                                     std::to_string(e.numbers.size())));
  }
  return e.numbers;
}

Rigid3d KittiCalibFile::RigidFromRT(const std::string& r_key, const std::string& t_key) const {
  const std::vector<double> r = Get(r_key, 9), t = Get(t_key, 3);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.data());
  m.topRightCorner<3, 1>() = Eigen::Vector3d(t[0], t[1], t[2]);
  return Rigid3d::FromMatrix4d(m);
}

Rigid3d KittiCalibFile::RigidFrom3x4(const std::string& key) const {
  const std::vector<double> v = Get(key, 12);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topRows<3>() = Eigen::Map<const Eigen::Matrix<double, 3, 4, Eigen::RowMajor>>(v.data());
  return Rigid3d::FromMatrix4d(m);
}

RectifiedProjection SplitProjection(const std::vector<double>& p) {
  RectifiedProjection out;
  out.fx = p[0];
  out.cx = p[2];
  out.fy = p[5];
  out.cy = p[6];
  // P[:, 3] = K b  =>  b = K^-1 P[:, 3].
  const double bz = p[11];
  out.offset_from_cam0 = Eigen::Vector3d((p[3] - out.cx * bz) / out.fx, (p[7] - out.cy * bz) / out.fy, bz);
  return out;
}

}  // namespace lvba
