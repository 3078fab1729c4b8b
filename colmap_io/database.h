#pragma once
// COLMAP 3.8's database.db (SQLite): cameras, images (with pose priors), keypoints, descriptors,
// matches and two_view_geometries, with COLMAP's exact schema (the CREATE statements are COLMAP's
// text, so sqlite_master compares equal), PRAGMA user_version 3800 and WAL journal.
//   pair_id = 2147483647 * min(id1, id2) + max(id1, id2); matches stored with id1 < id2.
//   keypoints: N x 6 float32 (x, y, a11, a12, a21, a22); N x 2 and N x 4 (x, y, scale,
//   orientation) are accepted on read. matches: M x 2 uint32. F, E, H: 9 float64, row-major;
//   qvec: 4 float64 (w first); tvec: 3 float64.
// Pose priors (our choice, documented in docs/formats.md): prior_q* = cam_from_world rotation, w first;
// prior_t* = the camera centre in the world frame, the cartesian location COLMAP's
// spatial_matcher (--SpatialMatching.is_gps 0) reads from these columns.

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"
#include "scene/camera.h"
#include "scene/types.h"

struct sqlite3;

namespace lvba {

using image_pair_t = uint64_t;
constexpr uint64_t kMaxNumImages = 2147483647;

image_pair_t ImagePairToPairId(image_t image_id1, image_t image_id2);
std::pair<image_t, image_t> PairIdToImagePair(image_pair_t pair_id);

struct DatabaseImage {
  image_t image_id = 0;
  std::string name;
  camera_t camera_id = 0;
  std::optional<Eigen::Quaterniond> prior_cam_from_world_rotation;
  std::optional<Eigen::Vector3d> prior_position_in_world;
};

// A keypoint with COLMAP's affine shape; (1, 0, 0, 1) is scale 1, orientation 0.
struct Keypoint {
  float x = 0, y = 0;
  float a11 = 1, a12 = 0, a21 = 0, a22 = 1;
};

struct FeatureMatch {
  point2D_t point2D_idx1 = 0;
  point2D_t point2D_idx2 = 0;
};
using FeatureMatches = std::vector<FeatureMatch>;

// COLMAP's TwoViewGeometry::ConfigurationType values.
enum class TwoViewConfig : int {
  kUndefined = 0,
  kDegenerate = 1,
  kCalibrated = 2,
  kUncalibrated = 3,
  kPlanar = 4,
  kPanoramic = 5,
  kPlanarOrPanoramic = 6,
  kWatermark = 7,
  kMultiple = 8,
};

struct TwoViewGeometry {
  TwoViewConfig config = TwoViewConfig::kUndefined;
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  // cam2_from_cam1.
  Eigen::Quaterniond qvec = Eigen::Quaterniond::Identity();
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();
  FeatureMatches inlier_matches;

  // The same geometry seen from image 2 to image 1 (F^T, E^T, H^-1, inverse pose, swapped
  // matches), as COLMAP stores a pair given with id1 > id2.
  TwoViewGeometry Inverted() const;
};

class Database {
 public:
  // A new database with COLMAP 3.8's schema. Throws IoError if `path` exists, so an earlier
  // output is never overwritten in place (write to a temporary, then rename).
  static Database Create(const std::string& path);
  // An existing database; throws FormatError naming the missing table or column.
  static Database Open(const std::string& path);

  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();
  void Close();

  void BeginTransaction();
  void EndTransaction();

  // With use_id the record keeps its id (COLMAP's use_camera_id / use_image_id); else SQLite's
  // autoincrement chooses and the chosen id is returned.
  camera_t WriteCamera(const Camera& camera, bool use_id = true);
  image_t WriteImage(const DatabaseImage& image, bool use_id = true);
  void WriteKeypoints(image_t image_id, const std::vector<Keypoint>& keypoints);
  void WriteDescriptors(image_t image_id, size_t rows, size_t cols,
                        const std::vector<uint8_t>& data);
  void WriteMatches(image_t image_id1, image_t image_id2, const FeatureMatches& matches);
  void WriteTwoViewGeometry(image_t image_id1, image_t image_id2,
                            const TwoViewGeometry& geometry);

  std::vector<Camera> ReadAllCameras() const;
  std::vector<DatabaseImage> ReadAllImages() const;
  std::vector<Keypoint> ReadKeypoints(image_t image_id) const;
  // Matches of (image_id1, image_id2) in that order (swapped back when stored the other way).
  FeatureMatches ReadMatches(image_t image_id1, image_t image_id2) const;
  std::vector<std::pair<image_pair_t, FeatureMatches>> ReadAllMatches() const;
  std::vector<std::pair<image_pair_t, TwoViewGeometry>> ReadTwoViewGeometries() const;

  size_t NumRows(const std::string& table) const;
  size_t NumKeypoints() const;
  const std::string& path() const { return path_; }

 private:
  Database(std::string path, sqlite3* db);
  void Exec(const std::string& sql) const;

  std::string path_;
  sqlite3* db_ = nullptr;
};

}  // namespace lvba
