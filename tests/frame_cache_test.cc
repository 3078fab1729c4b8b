// The run's cache of decoded images and read scans (dataset/frame_cache.h): what it returns is
// what reading the file returns, a file is read once while the budget allows, a file past the
// budget is read each time, and a missing file fails as an uncached read does.

#include <gtest/gtest.h>

#include "dataset/frame_cache.h"
#include "dataset/frame_scan.h"
#include "image/image_io.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

ImageRgb8 Gradient(int width, int height) {
  ImageRgb8 image(width, height);
  for (size_t k = 0; k < image.data.size(); ++k) image.data[k] = static_cast<uint8_t>((k * 7) % 251);
  return image;
}

Dataset OneFrameDataset(const testing::TempDir& dir) {
  Dataset d;
  WriteImagePng(dir / "a.png", Gradient(40, 30));
  Scan scan;
  for (int k = 0; k < 100; ++k) scan.push_back({float(k), float(k % 7), 1.5f, float(k % 3)});
  WriteScanBin(dir / "a.bin", scan);
  CameraFrame image;
  image.name = "a.png", image.image_path = dir / "a.png";
  d.camera_frames.push_back(image);
  LidarFrame lidar;
  lidar.scan_path = dir / "a.bin";
  // A sweep motion: the cached scan must be the deskewed one, as ReadFrameScan gives.
  lidar.sweep = SweepMotion{};
  lidar.sweep->ref_from_end.translation = Eigen::Vector3d(1, 0, 0);
  lidar.sweep->reference_fraction = 0;
  d.lidar_frames.push_back(lidar);
  return d;
}

TEST(FrameCache, ReturnsTheFilesContentAndReadsEachFileOnce) {
  testing::TempDir dir;
  Dataset d = OneFrameDataset(dir);
  const std::shared_ptr<const ImageRgb8> uncached = ReadCameraImage(d, 0);
  EXPECT_EQ(uncached->data, ReadImageRgb8(dir / "a.png").data);
  d.frame_cache = std::make_shared<FrameCache>(size_t(1) << 20);
  const auto first = ReadCameraImage(d, 0), second = ReadCameraImage(d, 0);
  EXPECT_EQ(first.get(), second.get());
  EXPECT_EQ(first->data, uncached->data);
  const auto scan = ReadLidarScan(d, 0);
  const ScanReadResult direct = ReadFrameScan(d.lidar_frames[0]);
  ASSERT_EQ(scan->points.size(), direct.points.size());
  for (size_t k = 0; k < direct.points.size(); ++k) {
    EXPECT_EQ(scan->points[k].x, direct.points[k].x) << k;
    EXPECT_EQ(scan->points[k].z, direct.points[k].z) << k;
  }
  EXPECT_NE(scan->points[99].x, 99.0f);  // deskewed, not the raw file
  EXPECT_EQ(ReadLidarScan(d, 0).get(), scan.get());
  const FrameCache::Stats stats = d.frame_cache->GetStats();
  EXPECT_EQ(stats.images_decoded, 1u);
  EXPECT_EQ(stats.scans_read, 1u);
  EXPECT_EQ(stats.hits, 2u);
  EXPECT_EQ(stats.bytes, 40u * 30 * 3 + 100 * sizeof(LidarPoint));
}

TEST(FrameCache, PastItsBudgetAFileIsReadEachTime) {
  testing::TempDir dir;
  Dataset d = OneFrameDataset(dir);
  d.frame_cache = std::make_shared<FrameCache>(40 * 30 * 3 - 1);  // one byte short of the image
  const auto first = ReadCameraImage(d, 0), second = ReadCameraImage(d, 0);
  EXPECT_NE(first.get(), second.get());
  EXPECT_EQ(first->data, second->data);
  EXPECT_EQ(ReadLidarScan(d, 0).get(), ReadLidarScan(d, 0).get());  // 1600 bytes: it fits
  const FrameCache::Stats stats = d.frame_cache->GetStats();
  EXPECT_EQ(stats.images_decoded, 2u);
  EXPECT_EQ(stats.bytes, 100 * sizeof(LidarPoint));
}

TEST(FrameCache, AMissingFileFailsAsAnUncachedReadDoes) {
  testing::TempDir dir;
  Dataset d = OneFrameDataset(dir);
  d.camera_frames[0].image_path = dir / "gone.png";
  d.frame_cache = std::make_shared<FrameCache>(size_t(1) << 20);
  for (int attempt = 0; attempt < 2; ++attempt) {
    try {
      ReadCameraImage(d, 0);
      ADD_FAILURE() << "read a missing file";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("gone.png"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(d.frame_cache->GetStats().bytes, 0u);
}

}  // namespace
}  // namespace lvba
