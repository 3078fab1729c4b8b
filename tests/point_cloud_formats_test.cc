// Our PCD/PLY readers against files written by PCL itself (the reference writer), and against
// truncated and garbled files, which must fail cleanly (PCL's own reader crashes on some).

#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <fstream>
#include <iterator>
#include <random>

#include "lidar/scan_io.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

pcl::PointCloud<pcl::PointXYZI> MakeCloud(int n) {
  pcl::PointCloud<pcl::PointXYZI> cloud;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-50, 50);
  for (int i = 0; i < n; ++i) {
    pcl::PointXYZI p;
    p.x = u(rng), p.y = u(rng), p.z = u(rng), p.intensity = std::abs(u(rng));
    cloud.push_back(p);
  }
  cloud[5].x = std::nanf("");  // a no-return point as drivers write it
  return cloud;
}

void ExpectSame(const pcl::PointCloud<pcl::PointXYZI>& cloud, const ScanReadResult& read) {
  ASSERT_EQ(read.points.size(), cloud.size() - 1);
  EXPECT_EQ(read.num_non_finite_dropped, 1u);
  for (size_t i = 0, j = 0; i < cloud.size(); ++i) {
    if (i == 5) continue;
    EXPECT_EQ(read.points[j].x, cloud[i].x);
    EXPECT_EQ(read.points[j].z, cloud[i].z);
    EXPECT_EQ(read.points[j].intensity, cloud[i].intensity);
    ++j;
  }
}

std::string ReadBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

TEST(PointCloudFormats, ReadsWhatPclWrites) {
  testing::TempDir dir;
  const auto cloud = MakeCloud(500);
  pcl::io::savePCDFileASCII(dir / "a.pcd", cloud);
  pcl::io::savePCDFileBinary(dir / "b.pcd", cloud);
  pcl::io::savePCDFileBinaryCompressed(dir / "c.pcd", cloud);
  pcl::io::savePLYFileBinary(dir / "d.ply", cloud);
  pcl::io::savePLYFileASCII(dir / "e.ply", cloud);
  ExpectSame(cloud, ReadScan(dir / "b.pcd"));
  ExpectSame(cloud, ReadScan(dir / "c.pcd"));
  ExpectSame(cloud, ReadScan(dir / "d.ply"));
  // ASCII files print floats with limited digits: compare loosely.
  for (const char* name : {"a.pcd", "e.ply"}) {
    const ScanReadResult r = ReadScan(dir / name);
    ASSERT_EQ(r.points.size(), cloud.size() - 1) << name;
    EXPECT_NEAR(r.points[10].y, cloud[11].y, 1e-3) << name;
  }
}

TEST(PointCloudFormats, TruncatedAndGarbledFilesFailCleanly) {
  testing::TempDir dir;
  const auto cloud = MakeCloud(60);
  pcl::io::savePCDFileBinary(dir / "b.pcd", cloud);
  pcl::io::savePCDFileBinaryCompressed(dir / "c.pcd", cloud);
  pcl::io::savePLYFileBinary(dir / "d.ply", cloud);
  std::mt19937 rng(7);
  for (const char* name : {"b.pcd", "c.pcd", "d.ply"}) {
    const std::string original = ReadBytes(dir / name);
    const std::string path = dir / (std::string("t_") + name);
    for (size_t length = 0; length < original.size(); length += 7) {
      std::ofstream(path, std::ios::binary | std::ios::trunc) << original.substr(0, length);
      EXPECT_THROW(ReadScan(path), Error) << name << " truncated to " << length;
    }
    for (int trial = 0; trial < 300; ++trial) {
      std::string garbled = original;
      for (int k = 0; k < 3; ++k) garbled[rng() % garbled.size()] = static_cast<char>(rng());
      std::ofstream(path, std::ios::binary | std::ios::trunc) << garbled;
      try {
        ReadScan(path);
      } catch (const Error&) {
      }
    }
  }
}

}  // namespace
}  // namespace lvba
