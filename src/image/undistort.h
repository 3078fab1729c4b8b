#pragma once
// Undistortion of images from a distorting camera model (OPENCV, RADIAL, ...) to the PINHOLE camera
// with the same focal lengths and principal point: each output pixel's ray is projected through
// the distorting model and sampled bilinearly. Pixels whose source falls outside are black.
// The photometric BA and the evaluation then work on pinhole images, as COLMAP's
// image_undistorter would hand them over.

#include "image/image.h"
#include "scene/camera.h"

namespace lvba {

// PINHOLE camera of the same size with fx, fy, cx, cy of `distorted` (SIMPLE_* models: f twice).
Camera PinholeOf(const Camera& distorted);

ImageRgb8 UndistortImage(const ImageRgb8& image, const Camera& distorted, const Camera& pinhole);

}  // namespace lvba
