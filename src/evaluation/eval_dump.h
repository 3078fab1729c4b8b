#pragma once
// Pictures of an evaluation for people: per-image comparisons, a PSNR-per-frame plot, the map.

#include <ostream>
#include <string>
#include <vector>

#include "evaluation/map_renderer.h"

namespace lvba {

struct ImageEvaluation;

// DIR/<name without extension>_compare.png: rendered | raw | |rendered - raw| x 4 (invalid pixels
// magenta in the first and last panel).
void WriteComparisonPng(const std::string& dir, const std::string& image_name, const RenderedImage& rendered,
                        const ImageRgb8& raw);
// A self-contained SVG line plot of PSNR per evaluated image.
void WritePsnrPlotSvg(const std::string& path, const std::vector<ImageEvaluation>& images);
// Binary little-endian PLY: float x y z, uchar red green blue (radiance clamped to 8 bits) and,
// with `normals` (one per map point), float nx ny nz.
void WriteRadianceMapPly(const std::string& path, const RadianceMap& map,
                         const std::vector<Eigen::Vector3f>* normals = nullptr);
// Its parts, for a map written a window at a time (pipeline/map_output.h): the header for
// `points` points, and point i of `map` as one binary record.
std::string RadianceMapPlyHeader(size_t points, bool normals);
void WriteRadianceMapPlyRecord(std::ostream& s, const RadianceMap& map, size_t i, const std::vector<Eigen::Vector3f>* normals);

}  // namespace lvba
