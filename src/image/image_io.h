#pragma once
// Image files through OpenCV (kept out of headers). Reading normalises what cameras write:
// grey images become three equal channels, 16-bit images are scaled to 8 bits, alpha is dropped.

#include <cstdint>
#include <string>
#include <vector>

#include "image/image.h"

namespace lvba {

struct ImageReadInfo {
  int source_channels = 0;
  int source_bit_depth = 0;
};

// Throws IoError (missing) or FormatError (not a decodable image), naming the file.
ImageRgb8 ReadImageRgb8(const std::string& path, ImageReadInfo* info = nullptr);
// PNG, written atomically.
void WriteImagePng(const std::string& path, const ImageRgb8& image);
// Encoded as the extension says (.png, .jpg, ...; JPEG at quality 95), written atomically.
void WriteImageFile(const std::string& path, const ImageRgb8& image);
// One-channel 16-bit PNG (row-major values), written atomically.
void WriteDepthPng16(const std::string& path, int width, int height, const std::vector<uint16_t>& values);
// Reads one back; throws FormatError unless the file is a one-channel 16-bit image.
std::vector<uint16_t> ReadDepthPng16(const std::string& path, int* width, int* height);

}  // namespace lvba
