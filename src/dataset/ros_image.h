#pragma once
// sensor_msgs/Image and sensor_msgs/CompressedImage payloads to image files the rest of lvba reads
// (OpenCV stays in ros_image.cc). Raw images are written as PNG in their own pixel format (colour,
// grey or 16-bit grey, so the loader's one-pixel-format check and 16-bit warning apply as to files);
// Bayer images are debayered; compressed images keep their bytes (no second JPEG loss).

#include <cstdint>
#include <string>
#include <vector>

namespace lvba {

struct RawRosImage {
  std::string encoding;  // sensor_msgs/image_encodings: rgb8, bgr8, rgba8, bgra8, mono8, mono16, bayer_*8
  uint32_t width = 0, height = 0, step = 0;
  bool is_bigendian = false;
  const uint8_t* data = nullptr;
  size_t size = 0;
};

// Encodings WriteRawRosImage accepts, for error messages.
std::string SupportedRosImageEncodings();

// Throws FormatError naming `where` (the bag, topic and stamp) for an unknown encoding or a buffer
// shorter than height * step; IoError when the file cannot be written.
void WriteRawRosImage(const RawRosImage& image, const std::string& png_path, const std::string& where);

// The file extension for a CompressedImage's `format` field ("jpeg", "png", "rgb8; jpeg compressed
// bgr8", ...): ".jpg" or ".png"; throws FormatError naming `where` for anything else.
std::string CompressedImageExtension(const std::string& format, const std::string& where);

}  // namespace lvba
