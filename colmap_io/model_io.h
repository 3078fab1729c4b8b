#pragma once
// Reading and writing a whole sparse model folder: COLMAP's files plus our side files.
//   points3D_normals.txt  "POINT3D_ID NX NY NZ" per point that has a normal (COLMAP has none)
//   exposures.txt         "NAME EPS" per image: relative exposure time, first image 1
// COLMAP ignores files it does not know, so a folder with side files still opens in COLMAP.

#include <string>

#include "scene/reconstruction.h"

namespace lvba {

enum class ModelFormat { kBinary, kText, kBoth };

// Binary when cameras.bin/images.bin/points3D.bin exist (COLMAP's preference), else text; then
// the side files when present. Validates cross references. Throws IoError/FormatError.
Reconstruction ReadModel(const std::string& dir);
// Creates `dir` when missing. Every file is written to a temporary and renamed into place.
void WriteModel(const std::string& dir, const Reconstruction& reconstruction,
                ModelFormat format = ModelFormat::kBoth);

// "NAME EPS" files (also used by lvba eval --exposures).
std::map<std::string, double> ReadExposuresFile(const std::string& path);
void WriteExposuresFile(const std::string& path, const Reconstruction& reconstruction);

}  // namespace lvba
