#include "lidar/scan_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "lidar/point_cloud_formats.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace lvba {
namespace {

std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

ScanReadResult ReadKittiBin(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw IoError(path + ": cannot open scan for reading");
  const std::vector<char> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (bytes.size() % (4 * sizeof(float)) != 0) {
    throw FormatError(path + ": KITTI .bin size " + std::to_string(bytes.size()) +
                      " is not a multiple of 16 bytes (float32 x y z intensity)");
  }
  ScanReadResult result;
  const size_t n = bytes.size() / (4 * sizeof(float));
  result.points.reserve(n);
  const float* v = reinterpret_cast<const float*>(bytes.data());
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[4 * i]) || !std::isfinite(v[4 * i + 1]) || !std::isfinite(v[4 * i + 2])) {
      ++result.num_non_finite_dropped;
      continue;
    }
    result.points.push_back({v[4 * i], v[4 * i + 1], v[4 * i + 2], std::isfinite(v[4 * i + 3]) ? v[4 * i + 3] : 0.0f});
  }
  return result;
}

}  // namespace

bool IsScanFile(const std::string& path) {
  const std::string ext = LowerExtension(path);
  return ext == ".bin" || ext == ".pcd" || ext == ".ply";
}

ScanReadResult ReadScan(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw IoError(path + ": scan file not found");
  const std::string ext = LowerExtension(path);
  if (ext == ".bin") return ReadKittiBin(path);
  if (ext == ".pcd") return ReadPcd(path);
  if (ext == ".ply") return ReadPly(path);
  throw FormatError(path + ": unknown scan format '" + ext + "' (expected .bin, .pcd or .ply)");
}

void WriteScanBin(const std::string& path, const Scan& scan) {
  static_assert(sizeof(LidarPoint) == 4 * sizeof(float), "packed KITTI layout");
  AtomicFile file(path);
  file.stream().write(reinterpret_cast<const char*>(scan.data()),
                      static_cast<std::streamsize>(scan.size() * sizeof(LidarPoint)));
  file.Commit();
}

}  // namespace lvba
