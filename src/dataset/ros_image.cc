#include "dataset/ros_image.h"

#include <algorithm>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "util/atomic_file.h"
#include "util/error.h"

namespace lvba {
namespace {

struct EncodingInfo {
  int cv_type;
  int bytes_per_pixel;
  int conversion;  // cv::cvtColor code to BGR / grey for imwrite, or -1
};

const std::map<std::string, EncodingInfo>& Encodings() {
  static const std::map<std::string, EncodingInfo> encodings = {
      {"rgb8", {CV_8UC3, 3, cv::COLOR_RGB2BGR}},
      {"bgr8", {CV_8UC3, 3, -1}},
      {"rgba8", {CV_8UC4, 4, cv::COLOR_RGBA2BGR}},
      {"bgra8", {CV_8UC4, 4, cv::COLOR_BGRA2BGR}},
      {"mono8", {CV_8UC1, 1, -1}},
      {"8UC1", {CV_8UC1, 1, -1}},
      {"mono16", {CV_16UC1, 2, -1}},
      {"16UC1", {CV_16UC1, 2, -1}},
      // OpenCV names Bayer patterns by the second row's first two pixels: ROS's RGGB is OpenCV's BG.
      {"bayer_rggb8", {CV_8UC1, 1, cv::COLOR_BayerBG2BGR}},
      {"bayer_bggr8", {CV_8UC1, 1, cv::COLOR_BayerRG2BGR}},
      {"bayer_gbrg8", {CV_8UC1, 1, cv::COLOR_BayerGR2BGR}},
      {"bayer_grbg8", {CV_8UC1, 1, cv::COLOR_BayerGB2BGR}},
  };
  return encodings;
}

}  // namespace

std::string SupportedRosImageEncodings() {
  std::string names;
  for (const auto& [name, info] : Encodings()) names += (names.empty() ? "" : ", ") + name;
  return names;
}

void WriteRawRosImage(const RawRosImage& image, const std::string& png_path, const std::string& where) {
  const auto it = Encodings().find(image.encoding);
  if (it == Encodings().end()) {
    throw FormatError(where + ": image encoding '" + image.encoding + "' is not supported (expected one of " +
                      SupportedRosImageEncodings() + ")");
  }
  const EncodingInfo& info = it->second;
  if (image.width == 0 || image.height == 0 || image.step < image.width * uint32_t(info.bytes_per_pixel) ||
      image.size < size_t(image.height) * image.step) {
    throw FormatError(where + ": image buffer of " + std::to_string(image.size) + " bytes does not hold " +
                      std::to_string(image.width) + "x" + std::to_string(image.height) + " " + image.encoding +
                      " pixels with step " + std::to_string(image.step));
  }
  cv::Mat view(int(image.height), int(image.width), info.cv_type, const_cast<uint8_t*>(image.data), image.step);
  cv::Mat pixels = view.clone();
  if (info.bytes_per_pixel == 2 && image.is_bigendian) {
    for (int r = 0; r < pixels.rows; ++r) {
      uint16_t* row = pixels.ptr<uint16_t>(r);
      for (int c = 0; c < pixels.cols; ++c) row[c] = uint16_t((row[c] >> 8) | (row[c] << 8));
    }
  }
  if (info.conversion >= 0) cv::cvtColor(pixels, pixels, info.conversion);
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", pixels, png)) throw IoError(png_path + ": PNG encoding failed");
  AtomicFile file(png_path);
  file.stream().write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
  file.Commit();
}

std::string CompressedImageExtension(const std::string& format, const std::string& where) {
  std::string lower = format;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower.find("jpeg") != std::string::npos || lower.find("jpg") != std::string::npos) return ".jpg";
  if (lower.find("png") != std::string::npos) return ".png";
  throw FormatError(where + ": compressed image format '" + format + "' is not supported (expected jpeg or png)");
}

}  // namespace lvba
