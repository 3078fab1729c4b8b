#include "lidar/scan_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "lidar/point_cloud_formats.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/readable_file.h"

namespace lvba {
namespace {

std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

ScanReadResult ReadKittiBin(const std::string& path) {
  RequireReadableFile(path, "the scan");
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
  std::vector<float> v(4 * n);
  if (!v.empty()) std::memcpy(v.data(), bytes.data(), v.size() * sizeof(float));  // a char buffer is not a float array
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
