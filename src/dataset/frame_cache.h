#pragma once
// Decoded images and read scans, kept for the stages of one run. Without it every stage and
// evaluation of `lvba run` reads the same files again (a KITTI run decoded each PNG eight times,
// 7 % of its CPU time in zlib and libpng, BENCHMARKS.md); a stage reads through ReadCameraImage /
// ReadLidarScan, which go through the dataset's cache when it has one.
//
// Entries are keyed by file path, so a dataset cut to a frame range or chunk shares them. What a
// stage gets is the file's content either way: the cache changes no result, only how often a file
// is decoded. It holds at most `budget_bytes`; past that, files are read each time again.

#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "dataset/dataset.h"
#include "image/image.h"
#include "lidar/scan_io.h"

namespace lvba {

class FrameCache {
 public:
  explicit FrameCache(size_t budget_bytes) : budget_bytes_(budget_bytes) {}

  // The decoded image / the frame's scan (deskewed as ReadFrameScan does); thread-safe. Two
  // threads asking for the same file at once may both decode it: the first stored copy is kept.
  std::shared_ptr<const ImageRgb8> Image(const std::string& path);
  std::shared_ptr<const ScanReadResult> Scan(const LidarFrame& frame);

  struct Stats {
    size_t images_decoded = 0, scans_read = 0;  // reads from disk
    size_t hits = 0;                            // reads saved
    size_t bytes = 0;                           // held now
  };
  Stats GetStats() const;

 private:
  // The stored entry of `key`, or `read()`'s result (stored while the budget allows).
  template <typename T, typename Read>
  std::shared_ptr<const T> Get(std::unordered_map<std::string, std::shared_ptr<const T>>* entries,
                               const std::string& key, std::atomic<size_t>* misses, Read read);

  const size_t budget_bytes_;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, std::shared_ptr<const ImageRgb8>> images_;
  std::unordered_map<std::string, std::shared_ptr<const ScanReadResult>> scans_;
  size_t bytes_ = 0;
  std::atomic<size_t> images_decoded_{0}, scans_read_{0}, hits_{0};
};

// Camera frame `i`'s image / LiDAR frame `j`'s scan, through dataset.frame_cache when set.
std::shared_ptr<const ImageRgb8> ReadCameraImage(const Dataset& dataset, size_t i);
std::shared_ptr<const ScanReadResult> ReadLidarScan(const Dataset& dataset, size_t j);

}  // namespace lvba
