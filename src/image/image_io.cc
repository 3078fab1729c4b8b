#include "image/image_io.h"

#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "util/atomic_file.h"
#include "util/error.h"

namespace lvba {

ImageRgb8 ReadImageRgb8(const std::string& path, ImageReadInfo* info) {
  if (!std::filesystem::is_regular_file(path)) throw IoError(path + ": image file not found");
  cv::Mat raw = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (raw.empty()) throw FormatError(path + ": not a decodable image (corrupt or unsupported)");
  if (info != nullptr) {
    info->source_channels = raw.channels();
    info->source_bit_depth = raw.depth() == CV_16U ? 16 : 8;
  }
  if (raw.depth() == CV_16U) raw.convertTo(raw, CV_8U, 1.0 / 257.0);
  if (raw.depth() != CV_8U) throw FormatError(path + ": unsupported pixel type (expected 8 or 16 bit)");
  cv::Mat rgb;
  switch (raw.channels()) {
    case 1:
      cv::cvtColor(raw, rgb, cv::COLOR_GRAY2RGB);
      break;
    case 3:
      cv::cvtColor(raw, rgb, cv::COLOR_BGR2RGB);
      break;
    case 4:
      cv::cvtColor(raw, rgb, cv::COLOR_BGRA2RGB);
      break;
    default:
      throw FormatError(path + ": " + std::to_string(raw.channels()) + " channels (expected 1, 3 or 4)");
  }
  ImageRgb8 image(rgb.cols, rgb.rows);
  for (int y = 0; y < rgb.rows; ++y) {
    std::memcpy(image.At(0, y), rgb.ptr<uint8_t>(y), size_t(rgb.cols) * 3);
  }
  return image;
}

namespace {

void WriteEncoded(const std::string& path, const cv::Mat& mat, const std::string& extension) {
  std::vector<uint8_t> encoded;
  const std::vector<int> params = {cv::IMWRITE_JPEG_QUALITY, 95};
  if (!cv::imencode(extension, mat, encoded, params)) throw IoError(path + ": " + extension + " encoding failed");
  AtomicFile file(path);
  file.stream().write(reinterpret_cast<const char*>(encoded.data()), static_cast<std::streamsize>(encoded.size()));
  file.Commit();
}

cv::Mat Bgr(const ImageRgb8& image) {
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace

void WriteImagePng(const std::string& path, const ImageRgb8& image) { WriteEncoded(path, Bgr(image), ".png"); }

void WriteImageFile(const std::string& path, const ImageRgb8& image) {
  const size_t dot = path.find_last_of('.');
  const std::string extension = dot == std::string::npos ? ".png" : path.substr(dot);
  WriteEncoded(path, Bgr(image), extension);
}

void WriteDepthPng16(const std::string& path, int width, int height, const std::vector<uint16_t>& values) {
  const cv::Mat depth(height, width, CV_16UC1, const_cast<uint16_t*>(values.data()));
  WriteEncoded(path, depth, ".png");
}

std::vector<uint16_t> ReadDepthPng16(const std::string& path, int* width, int* height) {
  const cv::Mat depth = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (depth.empty()) throw FormatError(path + ": not a readable image");
  if (depth.type() != CV_16UC1) throw FormatError(path + ": expected a one-channel 16-bit image");
  *width = depth.cols, *height = depth.rows;
  std::vector<uint16_t> values(size_t(depth.cols) * depth.rows);
  for (int y = 0; y < depth.rows; ++y) std::memcpy(&values[size_t(y) * depth.cols], depth.ptr<uint16_t>(y), depth.cols * 2);
  return values;
}

}  // namespace lvba
