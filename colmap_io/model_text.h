#pragma once
// COLMAP 3.8 sparse model as text: cameras.txt, images.txt, points3D.txt. Layout, comments and
// number formatting (17 significant digits, lossless) are COLMAP's own.

#include <string>

#include "scene/reconstruction.h"

namespace lvba {

// Reads the three files of `dir` into `reconstruction` (which should be empty). Accepts what
// COLMAP writes: comment lines, empty POINTS2D lines, empty tracks. Throws IoError/FormatError
// naming the file and line.
void ReadModelText(const std::string& dir, Reconstruction* reconstruction);
// Each file written atomically.
void WriteModelText(const std::string& dir, const Reconstruction& reconstruction);

}  // namespace lvba
