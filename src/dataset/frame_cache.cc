#include "dataset/frame_cache.h"

#include "dataset/frame_scan.h"
#include "image/image_io.h"

namespace lvba {
namespace {

size_t BytesOf(const ImageRgb8& image) { return image.data.size(); }
size_t BytesOf(const ScanReadResult& scan) { return scan.points.size() * sizeof(LidarPoint); }

}  // namespace

template <typename T, typename Read>
std::shared_ptr<const T> FrameCache::Get(std::unordered_map<std::string, std::shared_ptr<const T>>* entries,
                                         const std::string& key, std::atomic<size_t>* misses, Read read) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto found = entries->find(key);
    if (found != entries->end()) {
      ++hits_;
      return found->second;
    }
  }
  // Read outside the lock: decoding is the slow part, and other threads want other files.
  std::shared_ptr<const T> value = std::make_shared<const T>(read());
  ++*misses;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto [it, inserted] = entries->emplace(key, nullptr);
  if (!inserted && it->second != nullptr) return it->second;
  const size_t bytes = BytesOf(*value);
  if (bytes_ + bytes > budget_bytes_) {
    entries->erase(it);
    return value;
  }
  bytes_ += bytes;
  it->second = value;
  return value;
}

std::shared_ptr<const ImageRgb8> FrameCache::Image(const std::string& path) {
  return Get(&images_, path, &images_decoded_, [&] { return ReadImageRgb8(path); });
}

std::shared_ptr<const ScanReadResult> FrameCache::Scan(const LidarFrame& frame) {
  return Get(&scans_, frame.scan_path, &scans_read_, [&] { return ReadFrameScan(frame); });
}

FrameCache::Stats FrameCache::GetStats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {images_decoded_.load(), scans_read_.load(), hits_.load(), bytes_};
}

std::shared_ptr<const ImageRgb8> ReadCameraImage(const Dataset& dataset, size_t i) {
  const std::string& path = dataset.camera_frames.at(i).image_path;
  if (dataset.frame_cache != nullptr) return dataset.frame_cache->Image(path);
  return std::make_shared<const ImageRgb8>(ReadImageRgb8(path));
}

std::shared_ptr<const ScanReadResult> ReadLidarScan(const Dataset& dataset, size_t j) {
  const LidarFrame& frame = dataset.lidar_frames.at(j);
  if (dataset.frame_cache != nullptr) return dataset.frame_cache->Scan(frame);
  return std::make_shared<const ScanReadResult>(ReadFrameScan(frame));
}

}  // namespace lvba
