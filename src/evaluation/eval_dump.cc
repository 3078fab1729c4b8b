#include "evaluation/eval_dump.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "evaluation/evaluator.h"
#include "image/image_io.h"
#include "util/atomic_file.h"

namespace lvba {

void WriteComparisonPng(const std::string& dir, const std::string& image_name, const RenderedImage& rendered,
                        const ImageRgb8& raw) {
  const int w = raw.width, h = raw.height;
  ImageRgb8 panel(3 * w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t k = size_t(y) * w + x;
      const uint8_t* r = rendered.image.At(x, y);
      const uint8_t* o = raw.At(x, y);
      for (int c = 0; c < 3; ++c) {
        const bool valid = rendered.valid[k];
        const uint8_t magenta = c == 1 ? 0 : 255;
        panel.At(x, y)[c] = valid ? r[c] : magenta;
        panel.At(w + x, y)[c] = o[c];
        panel.At(2 * w + x, y)[c] = valid ? static_cast<uint8_t>(std::min(255, 4 * std::abs(int(r[c]) - int(o[c])))) : magenta;
      }
    }
  }
  WriteImagePng(dir + "/" + std::filesystem::path(image_name).stem().string() + "_compare.png", panel);
}

void WritePsnrPlotSvg(const std::string& path, const std::vector<ImageEvaluation>& images) {
  const double width = 800, height = 300, margin = 45;
  double lo = 1e9, hi = -1e9;
  for (const ImageEvaluation& e : images) {
    if (std::isfinite(e.psnr)) lo = std::min(lo, e.psnr), hi = std::max(hi, e.psnr);
  }
  if (lo > hi) lo = 0, hi = 1;
  lo = std::floor(lo - 1), hi = std::ceil(hi + 1);
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height << "\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << width / 2 << "\" y=\"18\" text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"14\">PSNR per frame (dB)</text>\n";
  for (int k = 0; k <= 4; ++k) {
    const double v = lo + (hi - lo) * k / 4, y = height - margin - (height - 2 * margin) * k / 4;
    s << "<line x1=\"" << margin << "\" x2=\"" << width - 10 << "\" y1=\"" << y << "\" y2=\"" << y
      << "\" stroke=\"#ddd\"/><text x=\"5\" y=\"" << y + 4 << "\" font-family=\"sans-serif\" font-size=\"11\">" << v << "</text>\n";
  }
  s << "<polyline fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"2\" points=\"";
  for (size_t i = 0; i < images.size(); ++i) {
    if (!std::isfinite(images[i].psnr)) continue;
    const double x = margin + (width - margin - 10) * (images.size() > 1 ? double(i) / (images.size() - 1) : 0.5);
    const double y = height - margin - (height - 2 * margin) * (images[i].psnr - lo) / (hi - lo);
    s << x << "," << y << " ";
  }
  s << "\"/>\n<text x=\"" << width / 2 << "\" y=\"" << height - 10
    << "\" text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"11\">evaluated image (" << images.size()
    << ")</text>\n</svg>\n";
  AtomicFile file(path, false);
  file.stream() << s.str();
  file.Commit();
}

std::string RadianceMapPlyHeader(size_t points, bool normals) {
  std::string h = "ply\nformat binary_little_endian 1.0\ncomment lvba coloured map: exposure-compensated radiance";
  if (normals) h += ", LiDAR plane normals (0 where none)";
  h += "\nelement vertex " + std::to_string(points) +
       "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (normals) h += "property float nx\nproperty float ny\nproperty float nz\n";
  return h + "end_header\n";
}

void WriteRadianceMapPlyRecord(std::ostream& s, const RadianceMap& map, size_t i, const std::vector<Eigen::Vector3f>* normals) {
  s.write(reinterpret_cast<const char*>(map.xyz[i].data()), 3 * sizeof(float));
  uint8_t rgb[3];
  for (int c = 0; c < 3; ++c) rgb[c] = ToByte(map.radiance[i][c]);
  s.write(reinterpret_cast<const char*>(rgb), 3);
  if (normals != nullptr) s.write(reinterpret_cast<const char*>((*normals)[i].data()), 3 * sizeof(float));
}

void WriteRadianceMapPly(const std::string& path, const RadianceMap& map, const std::vector<Eigen::Vector3f>* normals) {
  if (normals != nullptr && normals->size() != map.Size()) {
    throw std::invalid_argument("WriteRadianceMapPly: one normal per map point expected");
  }
  AtomicFile file(path);
  std::ostream& s = file.stream();
  s << RadianceMapPlyHeader(map.Size(), normals != nullptr);
  for (size_t i = 0; i < map.Size(); ++i) WriteRadianceMapPlyRecord(s, map, i, normals);
  file.Commit();
}

}  // namespace lvba
