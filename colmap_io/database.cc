#include "colmap_io/database.h"

#include <sqlite3.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "colmap_io/database_schema.h"
#include "util/error.h"
#include "util/readable_file.h"

namespace lvba {
namespace {

// One prepared statement; finalised on scope exit. Errors carry the database path and the SQLite
// message.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& path, const std::string& sql) : db_(db), path_(path) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      throw FormatError(path_ + ": SQL error (" + sqlite3_errmsg(db) + ") in: " + sql);
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void BindInt(int i, int64_t v) { Check(sqlite3_bind_int64(stmt_, i, v)); }
  void BindDouble(int i, double v) { Check(sqlite3_bind_double(stmt_, i, v)); }
  void BindNull(int i) { Check(sqlite3_bind_null(stmt_, i)); }
  void BindText(int i, const std::string& s) {
    Check(sqlite3_bind_text(stmt_, i, s.c_str(), static_cast<int>(s.size()), SQLITE_TRANSIENT));
  }
  void BindBlob(int i, const void* data, size_t bytes) {
    Check(sqlite3_bind_blob(stmt_, i, data, static_cast<int>(bytes), SQLITE_TRANSIENT));
  }
  // True while rows come; false when done.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw IoError(path_ + ": SQLite error: " + sqlite3_errmsg(db_));
  }
  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Double(int col) const { return sqlite3_column_double(stmt_, col); }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  size_t Bytes(int col) const { return static_cast<size_t>(sqlite3_column_bytes(stmt_, col)); }
  std::string Text(int col) const {
    const unsigned char* t = sqlite3_column_text(stmt_, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  // The blob of a column, checked to hold exactly `rows` x `cols` elements of `elem_bytes` each.
  // The expected size is compared by division, not by multiplying the counts: a corrupt header's
  // rows * cols * elem_bytes can wrap around to the blob's size (or end in a huge allocation).
  std::vector<char> Blob(int col, int64_t rows, int64_t cols, size_t elem_bytes, const std::string& what) const {
    const void* data = sqlite3_column_blob(stmt_, col);
    const size_t bytes = static_cast<size_t>(sqlite3_column_bytes(stmt_, col));
    const size_t row_bytes = static_cast<size_t>(cols) * elem_bytes;  // cols is small: checked by the callers
    const bool fits = rows >= 0 && cols > 0 && bytes % row_bytes == 0 && bytes / row_bytes == static_cast<size_t>(rows);
    if (!fits) {
      throw FormatError(path_ + ": " + what + ": blob has " + std::to_string(bytes) + " bytes, expected " +
                        std::to_string(rows) + " x " + std::to_string(cols) + " elements of " +
                        std::to_string(elem_bytes) + " bytes");
    }
    std::vector<char> out(bytes);
    if (bytes > 0) std::memcpy(out.data(), data, bytes);
    return out;
  }

 private:
  void Check(int rc) {
    if (rc != SQLITE_OK) throw IoError(path_ + ": SQLite bind error: " + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  const std::string& path_;
  sqlite3_stmt* stmt_ = nullptr;
};

void BindMatrix3d(Statement* s, int i, const Eigen::Matrix3d& m) {
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> row_major = m;
  s->BindBlob(i, row_major.data(), 9 * sizeof(double));
}

// A fixed-size float64 blob; COLMAP leaves NULL or a zero-size blob for values it never
// computed, which read as `fallback`.
template <int N>
Eigen::Matrix<double, N, 1> ColumnDoubles(const Statement& s, int col, const std::string& what,
                                          const Eigen::Matrix<double, N, 1>& fallback) {
  if (s.IsNull(col) || s.Bytes(col) == 0) return fallback;
  const std::vector<char> blob = s.Blob(col, 1, N, sizeof(double), what);
  Eigen::Matrix<double, N, 1> v;
  std::memcpy(v.data(), blob.data(), blob.size());
  return v;
}

Eigen::Matrix3d ColumnMatrix3d(const Statement& s, int col, const std::string& what) {
  const Eigen::Matrix<double, 9, 1> v =
      ColumnDoubles<9>(s, col, what, Eigen::Matrix<double, 9, 1>::Zero());
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(v.data());
}

FeatureMatches DecodeMatches(const Statement& s, int rows_col, const std::string& what) {
  const int64_t rows = s.Int(rows_col), cols = s.Int(rows_col + 1);
  if (rows == 0) return {};
  if (rows < 0 || cols != 2) {
    throw FormatError(what + ": expected M x 2 uint32 matches, found " + std::to_string(rows) +
                      " x " + std::to_string(cols));
  }
  const std::vector<char> blob = s.Blob(rows_col + 2, rows, 2, sizeof(uint32_t), what);
  FeatureMatches matches(rows);
  std::memcpy(matches.data(), blob.data(), blob.size());
  return matches;
}

void BindMatches(Statement* s, int rows_col, const FeatureMatches& matches) {
  static_assert(sizeof(FeatureMatch) == 2 * sizeof(uint32_t), "packed match layout");
  s->BindInt(rows_col, static_cast<int64_t>(matches.size()));
  s->BindInt(rows_col + 1, 2);
  s->BindBlob(rows_col + 2, matches.data(), matches.size() * sizeof(FeatureMatch));
}

FeatureMatches Swapped(const FeatureMatches& matches) {
  FeatureMatches out(matches.size());
  for (size_t i = 0; i < matches.size(); ++i) {
    out[i] = {matches[i].point2D_idx2, matches[i].point2D_idx1};
  }
  return out;
}

}  // namespace

image_pair_t ImagePairToPairId(image_t image_id1, image_t image_id2) {
  if (image_id1 > image_id2) std::swap(image_id1, image_id2);
  return kMaxNumImages * image_id1 + image_id2;
}

std::pair<image_t, image_t> PairIdToImagePair(image_pair_t pair_id) {
  const image_t image_id2 = static_cast<image_t>(pair_id % kMaxNumImages);
  const image_t image_id1 = static_cast<image_t>((pair_id - image_id2) / kMaxNumImages);
  return {image_id1, image_id2};
}

TwoViewGeometry TwoViewGeometry::Inverted() const {
  TwoViewGeometry out = *this;
  out.F = F.transpose();
  out.E = E.transpose();
  out.H = H.determinant() != 0 ? Eigen::Matrix3d(H.inverse()) : H;
  out.qvec = qvec.conjugate();
  out.tvec = -(out.qvec * tvec);
  out.inlier_matches = Swapped(inlier_matches);
  return out;
}

Database::Database(std::string path, sqlite3* db) : path_(std::move(path)), db_(db) {}

Database::Database(Database&& other) noexcept : path_(std::move(other.path_)), db_(other.db_) {
  other.db_ = nullptr;
}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    Close();
    path_ = std::move(other.path_);
    db_ = other.db_;
    other.db_ = nullptr;
  }
  return *this;
}

Database::~Database() { Close(); }

void Database::Close() {
  if (db_ != nullptr) {
    sqlite3_close_v2(db_);
    db_ = nullptr;
  }
}

void Database::Exec(const std::string& sql) const {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : "unknown error";
    sqlite3_free(error);
    throw IoError(path_ + ": SQLite error: " + message);
  }
}

Database Database::Create(const std::string& path) {
  if (std::filesystem::exists(path)) {
    throw IoError(path + ": already exists (refusing to overwrite a database in place)");
  }
  sqlite3* handle = nullptr;
  if (sqlite3_open_v2(path.c_str(), &handle, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                      nullptr) != SQLITE_OK) {
    const std::string message = handle ? sqlite3_errmsg(handle) : "out of memory";
    sqlite3_close_v2(handle);
    throw IoError(path + ": cannot create database (" + message + ")");
  }
  Database db(path, handle);
  // The same settings COLMAP 3.8 applies when it opens a database.
  db.Exec("PRAGMA synchronous=OFF; PRAGMA journal_mode=WAL; PRAGMA temp_store=MEMORY; "
          "PRAGMA foreign_keys=ON;");
  db.BeginTransaction();
  for (const char* sql : {kCreateCamerasTable, kCreateImagesTable, kCreateKeypointsTable,
                          kCreateDescriptorsTable, kCreateMatchesTable,
                          kCreateTwoViewGeometriesTable}) {
    db.Exec(sql);
  }
  db.Exec("PRAGMA user_version = 3800;");
  db.EndTransaction();
  return db;
}

Database Database::Open(const std::string& path) {
  RequireReadableFile(path, "the COLMAP database");
  sqlite3* handle = nullptr;
  if (sqlite3_open_v2(path.c_str(), &handle, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    const std::string message = handle ? sqlite3_errmsg(handle) : "out of memory";
    sqlite3_close_v2(handle);
    throw IoError(path + ": cannot open database (" + message + ")");
  }
  Database db(path, handle);
  for (const RequiredTable& table : kRequiredTables) {
    std::vector<std::string> columns;
    try {
      Statement s(handle, db.path_, std::string("PRAGMA table_info(") + table.name + ")");
      while (s.Step()) columns.push_back(s.Text(1));
    } catch (const Error&) {
      throw FormatError(path + ": not a COLMAP database (SQLite cannot read it)");
    }
    if (columns.empty()) {
      throw FormatError(path + ": not a COLMAP 3.8 database: table '" + table.name + "' missing");
    }
    for (const char* column : table.columns) {
      if (column == nullptr) break;
      bool found = false;
      for (const std::string& c : columns) found = found || c == column;
      if (!found) {
        throw FormatError(path + ": table '" + table.name + "' has no column '" + column + "'");
      }
    }
  }
  db.Exec("PRAGMA foreign_keys=ON;");
  return db;
}

void Database::BeginTransaction() { Exec("BEGIN TRANSACTION;"); }
void Database::EndTransaction() { Exec("END TRANSACTION;"); }

camera_t Database::WriteCamera(const Camera& camera, bool use_id) {
  Statement s(db_, path_,
              "INSERT INTO cameras(camera_id, model, width, height, params, prior_focal_length) "
              "VALUES(?, ?, ?, ?, ?, ?);");
  if (use_id) {
    s.BindInt(1, camera.camera_id);
  } else {
    s.BindNull(1);
  }
  s.BindInt(2, static_cast<int>(camera.model_id));
  s.BindInt(3, static_cast<int64_t>(camera.width));
  s.BindInt(4, static_cast<int64_t>(camera.height));
  s.BindBlob(5, camera.params.data(), camera.params.size() * sizeof(double));
  s.BindInt(6, camera.has_prior_focal_length ? 1 : 0);
  s.Step();
  return static_cast<camera_t>(sqlite3_last_insert_rowid(db_));
}

image_t Database::WriteImage(const DatabaseImage& image, bool use_id) {
  Statement s(db_, path_,
              "INSERT INTO images(image_id, name, camera_id, prior_qw, prior_qx, prior_qy, "
              "prior_qz, prior_tx, prior_ty, prior_tz) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?);");
  if (use_id) {
    s.BindInt(1, image.image_id);
  } else {
    s.BindNull(1);
  }
  s.BindText(2, image.name);
  s.BindInt(3, image.camera_id);
  if (image.prior_cam_from_world_rotation) {
    const Eigen::Quaterniond& q = *image.prior_cam_from_world_rotation;
    s.BindDouble(4, q.w());
    s.BindDouble(5, q.x());
    s.BindDouble(6, q.y());
    s.BindDouble(7, q.z());
  } else {
    for (int i = 4; i <= 7; ++i) s.BindNull(i);
  }
  for (int k = 0; k < 3; ++k) {
    if (image.prior_position_in_world) {
      s.BindDouble(8 + k, (*image.prior_position_in_world)[k]);
    } else {
      s.BindNull(8 + k);
    }
  }
  s.Step();
  return static_cast<image_t>(sqlite3_last_insert_rowid(db_));
}

void Database::WriteKeypoints(image_t image_id, const std::vector<Keypoint>& keypoints) {
  static_assert(sizeof(Keypoint) == 6 * sizeof(float), "packed keypoint layout");
  Statement s(db_, path_, "INSERT INTO keypoints(image_id, rows, cols, data) VALUES(?, ?, ?, ?);");
  s.BindInt(1, image_id);
  s.BindInt(2, static_cast<int64_t>(keypoints.size()));
  s.BindInt(3, 6);
  s.BindBlob(4, keypoints.data(), keypoints.size() * sizeof(Keypoint));
  s.Step();
}

void Database::WriteDescriptors(image_t image_id, size_t rows, size_t cols,
                                const std::vector<uint8_t>& data) {
  if (data.size() != rows * cols) {
    throw OptionError("descriptors of image " + std::to_string(image_id) + ": " +
                      std::to_string(data.size()) + " bytes for " + std::to_string(rows) + " x " +
                      std::to_string(cols));
  }
  Statement s(db_, path_,
              "INSERT INTO descriptors(image_id, rows, cols, data) VALUES(?, ?, ?, ?);");
  s.BindInt(1, image_id);
  s.BindInt(2, static_cast<int64_t>(rows));
  s.BindInt(3, static_cast<int64_t>(cols));
  s.BindBlob(4, data.data(), data.size());
  s.Step();
}

void Database::WriteMatches(image_t image_id1, image_t image_id2, const FeatureMatches& matches) {
  Statement s(db_, path_, "INSERT INTO matches(pair_id, rows, cols, data) VALUES(?, ?, ?, ?);");
  s.BindInt(1, static_cast<int64_t>(ImagePairToPairId(image_id1, image_id2)));
  BindMatches(&s, 2, image_id1 > image_id2 ? Swapped(matches) : matches);
  s.Step();
}

void Database::WriteTwoViewGeometry(image_t image_id1, image_t image_id2,
                                    const TwoViewGeometry& geometry) {
  const TwoViewGeometry g = image_id1 > image_id2 ? geometry.Inverted() : geometry;
  Statement s(db_, path_,
              "INSERT INTO two_view_geometries(pair_id, rows, cols, data, config, F, E, H, qvec, "
              "tvec) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?);");
  s.BindInt(1, static_cast<int64_t>(ImagePairToPairId(image_id1, image_id2)));
  BindMatches(&s, 2, g.inlier_matches);
  s.BindInt(5, static_cast<int>(g.config));
  BindMatrix3d(&s, 6, g.F);
  BindMatrix3d(&s, 7, g.E);
  BindMatrix3d(&s, 8, g.H);
  const double q[4] = {g.qvec.w(), g.qvec.x(), g.qvec.y(), g.qvec.z()};
  s.BindBlob(9, q, sizeof(q));
  s.BindBlob(10, g.tvec.data(), 3 * sizeof(double));
  s.Step();
}

std::vector<Camera> Database::ReadAllCameras() const {
  Statement s(db_, path_,
              "SELECT camera_id, model, width, height, params, prior_focal_length FROM cameras "
              "ORDER BY camera_id;");
  std::vector<Camera> cameras;
  while (s.Step()) {
    Camera camera;
    camera.camera_id = static_cast<camera_t>(s.Int(0));
    const int64_t model = s.Int(1);
    const std::string what = path_ + ": camera " + std::to_string(camera.camera_id);
    if (!IsKnownCameraModelId(static_cast<int>(model))) {
      throw FormatError(what + ": unknown camera model id " + std::to_string(model));
    }
    camera.model_id = static_cast<CameraModelId>(model);
    camera.width = static_cast<uint64_t>(s.Int(2));
    camera.height = static_cast<uint64_t>(s.Int(3));
    const size_t n = CameraModelNumParams(camera.model_id);
    const std::vector<char> blob = s.Blob(4, 1, static_cast<int64_t>(n), sizeof(double), what + " params");
    camera.params.resize(n);
    std::memcpy(camera.params.data(), blob.data(), blob.size());
    camera.has_prior_focal_length = s.Int(5) != 0;
    cameras.push_back(std::move(camera));
  }
  return cameras;
}

std::vector<DatabaseImage> Database::ReadAllImages() const {
  Statement s(db_, path_,
              "SELECT image_id, name, camera_id, prior_qw, prior_qx, prior_qy, prior_qz, "
              "prior_tx, prior_ty, prior_tz FROM images ORDER BY image_id;");
  std::vector<DatabaseImage> images;
  while (s.Step()) {
    DatabaseImage image;
    image.image_id = static_cast<image_t>(s.Int(0));
    image.name = s.Text(1);
    image.camera_id = static_cast<camera_t>(s.Int(2));
    bool has_q = true, has_t = true;
    for (int c = 3; c <= 6; ++c) has_q = has_q && !s.IsNull(c) && std::isfinite(s.Double(c));
    for (int c = 7; c <= 9; ++c) has_t = has_t && !s.IsNull(c) && std::isfinite(s.Double(c));
    if (has_q) {
      const Eigen::Quaterniond q(s.Double(3), s.Double(4), s.Double(5), s.Double(6));
      if (q.norm() > 1e-9) image.prior_cam_from_world_rotation = q.normalized();
    }
    if (has_t) image.prior_position_in_world = Eigen::Vector3d(s.Double(7), s.Double(8), s.Double(9));
    images.push_back(std::move(image));
  }
  return images;
}

std::vector<Keypoint> Database::ReadKeypoints(image_t image_id) const {
  Statement s(db_, path_, "SELECT rows, cols, data FROM keypoints WHERE image_id = ?;");
  s.BindInt(1, image_id);
  if (!s.Step()) return {};
  const int64_t rows = s.Int(0), cols = s.Int(1);
  const std::string what = path_ + ": keypoints of image " + std::to_string(image_id);
  if (rows == 0) return {};
  if (rows < 0 || (cols != 2 && cols != 4 && cols != 6)) {
    throw FormatError(what + ": expected N x 2, 4 or 6 float32, found " + std::to_string(rows) +
                      " x " + std::to_string(cols));
  }
  const std::vector<char> blob = s.Blob(2, rows, cols, sizeof(float), what);
  std::vector<float> values(blob.size() / sizeof(float));
  if (!values.empty()) std::memcpy(values.data(), blob.data(), blob.size());  // a char buffer is not a float array
  const float* v = values.data();
  std::vector<Keypoint> keypoints(rows);
  for (int64_t i = 0; i < rows; ++i) {
    const float* r = v + i * cols;
    Keypoint& k = keypoints[i];
    k.x = r[0];
    k.y = r[1];
    if (cols == 4) {  // x, y, scale, orientation
      k.a11 = r[2] * std::cos(r[3]);
      k.a12 = -r[2] * std::sin(r[3]);
      k.a21 = r[2] * std::sin(r[3]);
      k.a22 = r[2] * std::cos(r[3]);
    } else if (cols == 6) {
      k.a11 = r[2];
      k.a12 = r[3];
      k.a21 = r[4];
      k.a22 = r[5];
    }
  }
  return keypoints;
}

FeatureMatches Database::ReadMatches(image_t image_id1, image_t image_id2) const {
  Statement s(db_, path_, "SELECT rows, cols, data FROM matches WHERE pair_id = ?;");
  s.BindInt(1, static_cast<int64_t>(ImagePairToPairId(image_id1, image_id2)));
  if (!s.Step()) return {};
  FeatureMatches matches = DecodeMatches(s, 0, path_ + ": matches");
  return image_id1 > image_id2 ? Swapped(matches) : matches;
}

std::vector<std::pair<image_pair_t, FeatureMatches>> Database::ReadAllMatches() const {
  Statement s(db_, path_, "SELECT pair_id, rows, cols, data FROM matches ORDER BY pair_id;");
  std::vector<std::pair<image_pair_t, FeatureMatches>> out;
  while (s.Step()) {
    const image_pair_t pair_id = static_cast<image_pair_t>(s.Int(0));
    out.emplace_back(pair_id,
                     DecodeMatches(s, 1, path_ + ": matches of pair " + std::to_string(pair_id)));
  }
  return out;
}

std::vector<std::pair<image_pair_t, TwoViewGeometry>> Database::ReadTwoViewGeometries() const {
  Statement s(db_, path_,
              "SELECT pair_id, rows, cols, data, config, F, E, H, qvec, tvec FROM "
              "two_view_geometries ORDER BY pair_id;");
  std::vector<std::pair<image_pair_t, TwoViewGeometry>> out;
  while (s.Step()) {
    const image_pair_t pair_id = static_cast<image_pair_t>(s.Int(0));
    const std::string what = path_ + ": two_view_geometries of pair " + std::to_string(pair_id);
    TwoViewGeometry g;
    g.inlier_matches = DecodeMatches(s, 1, what);
    g.config = static_cast<TwoViewConfig>(s.Int(4));
    g.F = ColumnMatrix3d(s, 5, what + " F");
    g.E = ColumnMatrix3d(s, 6, what + " E");
    g.H = ColumnMatrix3d(s, 7, what + " H");
    const Eigen::Vector4d q =
        ColumnDoubles<4>(s, 8, what + " qvec", Eigen::Vector4d(1, 0, 0, 0));
    g.qvec = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    g.tvec = ColumnDoubles<3>(s, 9, what + " tvec", Eigen::Vector3d::Zero());
    out.emplace_back(pair_id, std::move(g));
  }
  return out;
}

size_t Database::NumRows(const std::string& table) const {
  Statement s(db_, path_, "SELECT COUNT(*) FROM " + table + ";");
  s.Step();
  return static_cast<size_t>(s.Int(0));
}

size_t Database::NumKeypoints() const {
  Statement s(db_, path_, "SELECT SUM(rows) FROM keypoints;");
  s.Step();
  return static_cast<size_t>(s.Int(0));
}

}  // namespace lvba
