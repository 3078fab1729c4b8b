// The ROS-free halves of bag reading: messages decoded by their stored definition (the livox
// CustomMsg path), PointCloud2 field tables and time conventions, raw image encodings.

#include <cstring>

#include <gtest/gtest.h>

#include "dataset/ros_image.h"
#include "dataset/ros_message_definition.h"
#include "dataset/ros_point_cloud.h"
#include "image/image_io.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

// Little-endian serialisation, as ROS1 writes it.
class Bytes {
 public:
  template <typename T>
  Bytes& Add(T v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    data.insert(data.end(), p, p + sizeof(T));
    return *this;
  }
  Bytes& Text(const std::string& s) {
    Add(uint32_t(s.size()));
    data.insert(data.end(), s.begin(), s.end());
    return *this;
  }
  std::vector<uint8_t> data;
};

const char* kLivoxDefinition =
    "Header header\nuint64 timebase # first point\nuint32 point_num\nuint8 lidar_id\nuint8[3] rsvd\n"
    "CustomPoint[] points\nint32 MAGIC=7\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n"
    "================================================================================\n"
    "MSG: livox_ros_driver/CustomPoint\nuint32 offset_time\nfloat32 x\nfloat32 y\nfloat32 z\n"
    "uint8 reflectivity\nuint8 tag\nuint8 line\n";

Bytes LivoxMessage(uint64_t timebase, const std::vector<std::array<float, 4>>& points) {
  Bytes b;
  b.Add(uint32_t(5)).Add(uint32_t(1700000000)).Add(uint32_t(250000000)).Text("livox_frame");
  b.Add(timebase).Add(uint32_t(points.size())).Add(uint8_t(0)).Add(uint8_t(0)).Add(uint8_t(0)).Add(uint8_t(0));
  b.Add(uint32_t(points.size()));
  for (size_t i = 0; i < points.size(); ++i) {
    b.Add(uint32_t(i * 1000000)).Add(points[i][0]).Add(points[i][1]).Add(points[i][2]);
    b.Add(uint8_t(points[i][3])).Add(uint8_t(0)).Add(uint8_t(3));
  }
  return b;
}

TEST(RosMessageDefinition, DecodesNestedArraysStringsAndTimesExactly) {
  const RosMessageDefinition def("livox_ros_driver/CustomMsg", kLivoxDefinition);
  EXPECT_EQ(def.FieldNames(), (std::vector<std::string>{"header", "timebase", "point_num", "lidar_id", "rsvd", "points"}));
  const uint64_t timebase = 1700000000250000123ULL;  // beyond a double's 53 bits
  const Bytes b = LivoxMessage(timebase, {{1, 2, 3, 40}, {4, 5, 6, 50}});
  const RosValue m = def.Decode(b.data.data(), b.data.size());
  const std::string t = "test";
  EXPECT_EQ(m.Field("header", t).Field("frame_id", t).text, "livox_frame");
  EXPECT_DOUBLE_EQ(m.Field("header", t).Field("stamp", t).number, 1700000000.25);
  EXPECT_EQ(m.Field("timebase", t).integer, timebase);
  EXPECT_EQ(m.Field("rsvd", t).elements.size(), 3u);
  const RosValue& points = m.Field("points", t);
  ASSERT_EQ(points.elements.size(), 2u);
  EXPECT_EQ(points.elements[1].Field("offset_time", t).integer, 1000000u);
  EXPECT_FLOAT_EQ(float(points.elements[1].Field("y", t).number), 5.f);
  EXPECT_EQ(points.elements[1].Field("line", t).integer, 3u);
  EXPECT_FALSE(m.HasField("MAGIC"));  // constants carry no data
}

TEST(RosMessageDefinition, RejectsTruncatedAndMismatchedDataAndBadDefinitions) {
  const RosMessageDefinition def("livox_ros_driver/CustomMsg", kLivoxDefinition);
  Bytes b = LivoxMessage(1, {{1, 2, 3, 4}});
  try {
    def.Decode(b.data.data(), b.data.size() - 1);
    FAIL() << "truncated message decoded";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("ends after"), std::string::npos) << e.what();
  }
  b.Add(uint8_t(9));
  EXPECT_THROW(def.Decode(b.data.data(), b.data.size()), FormatError);  // a byte left over
  // A point count far beyond the bytes must fail before allocating for it.
  Bytes huge;
  huge.Add(uint32_t(0xffffffffu));
  const RosMessageDefinition floats("x/Floats", "float32[] values\n");
  EXPECT_THROW(floats.Decode(huge.data.data(), huge.data.size()), FormatError);
  try {
    RosMessageDefinition("x/Bad", "Missing thing\n");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("x/Missing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RosMessageDefinition("x/Bad", "uint8[x] broken\n"), FormatError);
}

TEST(RosPointCloud, LivoxCustomMsgTimesAreTimebasePlusOffsets) {
  const RosMessageDefinition def("livox_ros_driver/CustomMsg", kLivoxDefinition);
  const uint64_t timebase = 1700000000000000000ULL + 500000000ULL;  // .5 s
  const Bytes b = LivoxMessage(timebase, {{1, 2, 3, 10}, {0, 0, 0, 0}, {7, 8, 9, 20}});
  const DecodedSweep s = DecodeLivoxCustomMsg(def.Decode(b.data.data(), b.data.size()), "bag");
  ASSERT_EQ(s.points.size(), 2u);  // the origin point is a missing return
  EXPECT_EQ(s.dropped, 1u);
  EXPECT_NEAR(s.times[0] - 1700000000.0, 0.5, 1e-6);
  EXPECT_NEAR(s.times[1] - 1700000000.0, 0.502, 1e-6);  // third point: 2 ms after the base
  EXPECT_FLOAT_EQ(s.points[1].x, 7.f);
  EXPECT_FLOAT_EQ(s.points[1].intensity, 20.f);
}

struct CloudCase {
  std::string time_field;
  uint8_t datatype;
  double stamp;
  double expected_second_time;  // absolute
};

class RosPointCloudTimes : public ::testing::TestWithParam<CloudCase> {};

TEST_P(RosPointCloudTimes, EachDriverConventionGivesAbsoluteTimes) {
  const CloudCase& c = GetParam();
  PointCloud2View view;
  view.stamp = c.stamp;
  view.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"intensity", 12, 7, 1}, {c.time_field, 16, c.datatype, 1}};
  view.point_step = 24, view.num_points = 2, view.width = 2, view.row_step = 48;
  std::vector<uint8_t> data(48, 0);
  for (int k = 0; k < 2; ++k) {
    const float xyz[4] = {1.f + k, 2.f, 3.f, 0.5f};
    std::memcpy(data.data() + k * 24, xyz, 16);
  }
  // Second point: 0.05 s into the sweep in the field's own unit.
  if (c.datatype == 7) { const float v = 0.05f; std::memcpy(data.data() + 40, &v, 4); }
  if (c.datatype == 6) { const uint32_t v = 50000000; std::memcpy(data.data() + 40, &v, 4); }
  if (c.datatype == 8) { const double v = c.stamp + 0.05; std::memcpy(data.data() + 40, &v, 8); }
  if (c.datatype == 8) { const double v = c.stamp; std::memcpy(data.data() + 16, &v, 8); }
  view.data = data.data(), view.size = data.size();
  const DecodedSweep s = DecodePointCloud2(view, "bag");
  EXPECT_EQ(s.time_field, c.time_field);
  ASSERT_EQ(s.times.size(), 2u);
  EXPECT_NEAR(s.times[1], c.expected_second_time, 1e-6);
  EXPECT_FLOAT_EQ(s.points[1].x, 2.f);
  EXPECT_FLOAT_EQ(s.points[0].intensity, 0.5f);
}

INSTANTIATE_TEST_SUITE_P(Drivers, RosPointCloudTimes,
                         ::testing::Values(CloudCase{"time", 7, 1000.0, 1000.05},       // Velodyne
                                           CloudCase{"t", 6, 1000.0, 1000.05},          // Ouster
                                           CloudCase{"offset_time", 6, 1000.0, 1000.05},  // Livox
                                           CloudCase{"timestamp", 8, 1000.0, 1000.05}));  // Hesai

TEST(RosPointCloud, RejectsCloudsItCannotRead) {
  PointCloud2View view;
  view.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}};
  view.point_step = 12, view.num_points = 1, view.width = 1;
  std::vector<uint8_t> data(12, 0);
  view.data = data.data(), view.size = data.size();
  try {
    DecodePointCloud2(view, "rec.bag: /points at 1.0");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("needs fields x y z"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rec.bag"), std::string::npos) << e.what();
  }
  view.fields.push_back({"z", 8, 7, 1});
  view.num_points = 2;  // more points than bytes
  EXPECT_THROW(DecodePointCloud2(view, "bag"), FormatError);
  view.num_points = 1;
  view.is_bigendian = true;
  EXPECT_THROW(DecodePointCloud2(view, "bag"), FormatError);
}

TEST(RosImage, EncodingsDecodeToTheRightColours) {
  testing::TempDir dir;
  // A uniform orange image as each encoding carries it.
  const uint8_t r = 200, g = 120, b = 40;
  for (const std::string encoding : {"rgb8", "bgr8", "rgba8", "bayer_rggb8", "bayer_bggr8", "bayer_gbrg8", "bayer_grbg8"}) {
    const int w = 8, h = 6;
    const int channels = encoding == "rgb8" || encoding == "bgr8" ? 3 : encoding == "rgba8" ? 4 : 1;
    std::vector<uint8_t> data(size_t(w) * h * channels);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        uint8_t* q = data.data() + (size_t(y) * w + x) * channels;
        if (encoding == "rgb8") q[0] = r, q[1] = g, q[2] = b;
        if (encoding == "bgr8") q[0] = b, q[1] = g, q[2] = r;
        if (encoding == "rgba8") q[0] = r, q[1] = g, q[2] = b, q[3] = 255;
        if (channels == 1) {
          // The 2x2 pattern's letters name the colours at (0,0) (1,0) (0,1) (1,1).
          const std::string pattern = encoding.substr(6, 4);
          const char c = pattern[(y % 2) * 2 + (x % 2)];
          q[0] = c == 'r' ? r : c == 'g' ? g : b;
        }
      }
    }
    const std::string path = dir / (encoding + ".png");
    WriteRawRosImage({encoding, uint32_t(w), uint32_t(h), uint32_t(w * channels), false, data.data(), data.size()}, path, "bag");
    const ImageRgb8 image = ReadImageRgb8(path);
    const uint8_t* p = image.At(4, 3);  // inside, away from the border interpolation
    EXPECT_NEAR(p[0], r, 2) << encoding;
    EXPECT_NEAR(p[1], g, 2) << encoding;
    EXPECT_NEAR(p[2], b, 2) << encoding;
  }
  // mono16 stays 16-bit in the file (the loader scales it, and warns, as for 16-bit PNGs), in
  // either byte order.
  for (const bool big_endian : {false, true}) {
    const uint16_t value = 51400;  // 200 * 257
    std::vector<uint8_t> mono(2 * 4 * 2);
    for (size_t i = 0; i < mono.size(); i += 2) {
      mono[i] = uint8_t(big_endian ? value >> 8 : value & 0xff);
      mono[i + 1] = uint8_t(big_endian ? value & 0xff : value >> 8);
    }
    const std::string path = dir / "mono16.png";
    WriteRawRosImage({"mono16", 4, 2, 8, big_endian, mono.data(), mono.size()}, path, "bag");
    ImageReadInfo info;
    const ImageRgb8 image = ReadImageRgb8(path, &info);
    EXPECT_EQ(info.source_bit_depth, 16);
    EXPECT_EQ(image.At(1, 1)[0], 200) << big_endian;
  }
  std::vector<uint8_t> data(16, 0);
  try {
    WriteRawRosImage({"yuv422", 4, 2, 8, false, data.data(), data.size()}, dir / "x.png", "rec.bag: /camera at 3.0");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("'yuv422' is not supported"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bayer_rggb8"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WriteRawRosImage({"rgb8", 4, 2, 12, false, data.data(), data.size()}, dir / "y.png", "bag"), FormatError);
  EXPECT_EQ(CompressedImageExtension("rgb8; jpeg compressed bgr8", "bag"), ".jpg");
  EXPECT_EQ(CompressedImageExtension("png", "bag"), ".png");
  EXPECT_THROW(CompressedImageExtension("tiff", "bag"), FormatError);
}

}  // namespace
}  // namespace lvba
