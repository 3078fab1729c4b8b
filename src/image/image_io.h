#pragma once
// Image files through OpenCV (kept out of headers). Reading normalises what cameras write:
// grey images become three equal channels, 16-bit images are scaled to 8 bits, alpha is dropped.

#include <string>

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

}  // namespace lvba
