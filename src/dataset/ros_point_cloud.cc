#include "dataset/ros_point_cloud.h"

#include <cmath>
#include <cstring>

#include "util/error.h"

namespace lvba {
namespace {

constexpr int kDatatypeSize[9] = {0, 1, 1, 2, 2, 4, 4, 4, 8};

double ReadAs(const uint8_t* p, uint8_t datatype) {
  switch (datatype) {
    case 1: return double(*reinterpret_cast<const int8_t*>(p));
    case 2: return double(*p);
    case 3: { int16_t v; std::memcpy(&v, p, 2); return v; }
    case 4: { uint16_t v; std::memcpy(&v, p, 2); return v; }
    case 5: { int32_t v; std::memcpy(&v, p, 4); return v; }
    case 6: { uint32_t v; std::memcpy(&v, p, 4); return v; }
    case 7: { float v; std::memcpy(&v, p, 4); return v; }
    default: { double v; std::memcpy(&v, p, 8); return v; }
  }
}

const PointField* Find(const std::vector<PointField>& fields, const std::string& name) {
  for (const PointField& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

bool Usable(const LidarPoint& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && !(p.x == 0 && p.y == 0 && p.z == 0);
}

}  // namespace

DecodedSweep DecodePointCloud2(const PointCloud2View& cloud, const std::string& where) {
  if (cloud.is_bigendian) throw FormatError(where + ": big-endian PointCloud2 is not supported");
  std::string names;
  for (const PointField& f : cloud.fields) {
    names += (names.empty() ? "" : " ") + f.name;
    if (f.datatype < 1 || f.datatype > 8) {
      throw FormatError(where + ": PointCloud2 field '" + f.name + "' has datatype " + std::to_string(f.datatype) +
                        " (expected 1..8)");
    }
    if (f.offset + kDatatypeSize[f.datatype] > cloud.point_step) {
      throw FormatError(where + ": PointCloud2 field '" + f.name + "' lies outside point_step " + std::to_string(cloud.point_step));
    }
  }
  const PointField* x = Find(cloud.fields, "x");
  const PointField* y = Find(cloud.fields, "y");
  const PointField* z = Find(cloud.fields, "z");
  if (!x || !y || !z) throw FormatError(where + ": PointCloud2 needs fields x y z, has: " + names);
  const PointField* intensity = Find(cloud.fields, "intensity");
  if (!intensity) intensity = Find(cloud.fields, "reflectivity");
  // Time conventions by driver; `scale` turns the field into seconds, `absolute` says whether it is
  // a time of day or an offset after the header stamp.
  struct TimeConvention { const char* name; double scale; bool absolute; };
  const TimeConvention conventions[] = {{"time", 1.0, false}, {"t", 1e-9, false}, {"offset_time", 1e-9, false},
                                        {"timestamp", 1.0, true}};
  const PointField* time = nullptr;
  TimeConvention convention{"", 0, false};
  for (const TimeConvention& c : conventions) {
    if ((time = Find(cloud.fields, c.name))) {
      convention = c;
      break;
    }
  }
  const size_t needed = size_t(cloud.num_points) * cloud.point_step;
  const bool dense_rows = cloud.row_step == 0 || cloud.row_step == cloud.width * cloud.point_step;
  if (!dense_rows || cloud.size < needed) {
    throw FormatError(where + ": PointCloud2 data has " + std::to_string(cloud.size) + " bytes, expected " +
                      std::to_string(needed) + " (" + std::to_string(cloud.num_points) + " points of " +
                      std::to_string(cloud.point_step) + " bytes, rows without padding)");
  }
  DecodedSweep sweep;
  sweep.stamp = cloud.stamp;
  sweep.time_field = convention.name;
  sweep.points.reserve(cloud.num_points);
  if (time) sweep.times.reserve(cloud.num_points);
  for (uint32_t i = 0; i < cloud.num_points; ++i) {
    const uint8_t* p = cloud.data + size_t(i) * cloud.point_step;
    LidarPoint point;
    point.x = float(ReadAs(p + x->offset, x->datatype));
    point.y = float(ReadAs(p + y->offset, y->datatype));
    point.z = float(ReadAs(p + z->offset, z->datatype));
    point.intensity = intensity ? float(ReadAs(p + intensity->offset, intensity->datatype)) : 0.f;
    if (!Usable(point)) {
      ++sweep.dropped;
      continue;
    }
    sweep.points.push_back(point);
    if (time) {
      const double value = ReadAs(p + time->offset, time->datatype) * convention.scale;
      sweep.times.push_back(convention.absolute ? value : cloud.stamp + value);
    }
  }
  return sweep;
}

DecodedSweep DecodeLivoxCustomMsg(const RosValue& message, const std::string& where) {
  const std::string type = where + ": livox CustomMsg";
  DecodedSweep sweep;
  sweep.stamp = message.Field("header", type).Field("stamp", type).number;
  sweep.time_field = "offset_time";
  const RosValue& timebase = message.Field("timebase", type);
  // Nanoseconds since the epoch do not fit a double exactly; split before adding the offsets.
  const double base = double(timebase.integer / 1000000000ULL) + double(timebase.integer % 1000000000ULL) * 1e-9;
  const RosValue& points = message.Field("points", type);
  sweep.points.reserve(points.elements.size());
  sweep.times.reserve(points.elements.size());
  for (const RosValue& p : points.elements) {
    LidarPoint point;
    point.x = float(p.Field("x", type).number);
    point.y = float(p.Field("y", type).number);
    point.z = float(p.Field("z", type).number);
    point.intensity = float(p.Field("reflectivity", type).number);
    if (!Usable(point)) {
      ++sweep.dropped;
      continue;
    }
    sweep.points.push_back(point);
    sweep.times.push_back(base + double(p.Field("offset_time", type).integer) * 1e-9);
  }
  return sweep;
}

}  // namespace lvba
