#include "colmap_io/model_io.h"

#include <filesystem>
#include <vector>
#include <iomanip>

#include "colmap_io/model_binary.h"
#include "colmap_io/model_text.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/text_lines.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;

constexpr const char* kNormalsFile = "points3D_normals.txt";
constexpr const char* kExposuresFile = "exposures.txt";

// The model files of one kind (".bin" or ".txt") that are not there. A link counts as there even
// when it leads nowhere, so that its reader says what is wrong with it.
std::vector<std::string> MissingFiles(const std::string& dir, const char* ext) {
  std::vector<std::string> missing;
  for (const char* base : {"cameras", "images", "points3D"}) {
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(dir + "/" + base + ext, ec))) missing.push_back(std::string(base) + ext);
  }
  return missing;
}

void ReadNormals(const std::string& path, Reconstruction* reconstruction) {
  TextLineReader reader(path);
  std::string line;
  while (reader.NextDataLine(&line)) {
    const std::vector<std::string> f = SplitFields(line);
    unsigned long long id;
    double n[3];
    if (f.size() != 4 || !ParseUint64(f[0], &id) || !ParseDouble(f[1], &n[0]) ||
        !ParseDouble(f[2], &n[1]) || !ParseDouble(f[3], &n[2])) {
      reader.Fail("expected 'POINT3D_ID NX NY NZ'");
    }
    if (!reconstruction->ExistsPoint3D(id)) reader.Fail("unknown POINT3D_ID " + f[0]);
    const Eigen::Vector3d normal(n[0], n[1], n[2]);
    if (normal.norm() < 1e-9) reader.Fail("zero normal");
    reconstruction->GetPoint3D(id).normal = normal.normalized();
  }
}

void WriteNormals(const std::string& path, const Reconstruction& reconstruction) {
  AtomicFile file(path, false);
  std::ostream& s = file.stream();
  s << std::setprecision(17) << "# lvba side file: plane normal of each 3D point (world frame)\n"
    << "#   POINT3D_ID, NX, NY, NZ\n";
  for (const auto& [id, point] : reconstruction.Points3D()) {
    if (!point.normal) continue;
    s << id << " " << point.normal->x() << " " << point.normal->y() << " " << point.normal->z()
      << "\n";
  }
  file.Commit();
}

}  // namespace

std::map<std::string, double> ReadExposuresFile(const std::string& path) {
  TextLineReader reader(path);
  std::map<std::string, double> exposures;
  std::string line;
  while (reader.NextDataLine(&line)) {
    const std::vector<std::string> f = SplitFields(line);
    double eps;
    if (f.size() != 2 || !ParseDouble(f[1], &eps)) reader.Fail("expected 'NAME EPS'");
    if (!(eps > 0)) reader.Fail("exposure of " + f[0] + " must be positive, got " + f[1]);
    if (!exposures.emplace(f[0], eps).second) reader.Fail("duplicate image name " + f[0]);
  }
  return exposures;
}

void WriteExposuresFile(const std::string& path, const Reconstruction& reconstruction) {
  AtomicFile file(path, false);
  std::ostream& s = file.stream();
  s << std::setprecision(17) << "# relative exposure time per image (first image 1)\n"
    << "#   NAME, EPS\n";
  for (const auto& [id, image] : reconstruction.Images()) {
    s << image.name << " " << image.exposure << "\n";
  }
  file.Commit();
}

Reconstruction ReadModel(const std::string& dir) {
  Reconstruction reconstruction;
  const std::vector<std::string> missing_bin = MissingFiles(dir, ".bin"), missing_txt = MissingFiles(dir, ".txt");
  if (missing_bin.empty()) {
    ReadModelBinary(dir, &reconstruction);
  } else if (missing_txt.empty()) {
    ReadModelText(dir, &reconstruction);
  } else {
    // Named from the kind that is nearer complete: the files a user most likely lost.
    const std::vector<std::string>& missing = missing_bin.size() <= missing_txt.size() ? missing_bin : missing_txt;
    std::string names;
    for (const std::string& m : missing) names += (names.empty() ? "" : ", ") + m;
    throw IoError(dir + ": not a COLMAP sparse model: " + names + " missing (expected cameras, images and points3D as "
                        ".bin or .txt)");
  }
  const std::string problem = reconstruction.Validate();
  if (!problem.empty()) {
    // Each file parsed on its own; which one lost the record the others refer to cannot be told.
    const char* ext = missing_bin.empty() ? ".bin" : ".txt";
    throw FormatError(dir + ": inconsistent model (cameras" + ext + ", images" + ext + ", points3D" + ext + "): " + problem);
  }
  if (fs::exists(dir + "/" + kNormalsFile)) {
    ReadNormals(dir + "/" + kNormalsFile, &reconstruction);
  }
  if (fs::exists(dir + "/" + kExposuresFile)) {
    const std::string path = dir + "/" + kExposuresFile;
    for (const auto& [name, eps] : ReadExposuresFile(path)) {
      const Image* image = reconstruction.FindImageWithName(name);
      if (image == nullptr) throw FormatError(path + ": image " + name + " is not in the model");
      reconstruction.GetImage(image->image_id).exposure = eps;
    }
  }
  return reconstruction;
}

void WriteModel(const std::string& dir, const Reconstruction& reconstruction, ModelFormat format) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir + ": cannot create folder (" + ec.message() + ")");
  if (format != ModelFormat::kText) WriteModelBinary(dir, reconstruction);
  if (format != ModelFormat::kBinary) WriteModelText(dir, reconstruction);
  WriteNormals(dir + "/" + kNormalsFile, reconstruction);
  WriteExposuresFile(dir + "/" + kExposuresFile, reconstruction);
}

}  // namespace lvba
