#include <gtest/gtest.h>

#include <sqlite3.h>

#include <filesystem>
#include <fstream>

#include "colmap_io/database.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

using testing::TempDir;

Camera MakeCamera(camera_t id) {
  Camera camera;
  camera.camera_id = id;
  camera.model_id = CameraModelId::kOpenCV;
  camera.width = 1242;
  camera.height = 375;
  camera.params = {721.5, 721.5, 609.6, 172.9, -0.1, 0.01, 0.001, -0.002};
  return camera;
}

void ExecSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sql;
  sqlite3_close(db);
}

// A database of one camera and two images (ids 1 and 2), for rows written by hand.
void CreateWithTwoImages(const std::string& path) {
  Database db = Database::Create(path);
  db.WriteCamera(MakeCamera(1));
  db.WriteImage({1, "a.png", 1, std::nullopt, std::nullopt});
  db.WriteImage({2, "b.png", 1, std::nullopt, std::nullopt});
}

TEST(Database, PairIdIsColmaps) {
  EXPECT_EQ(ImagePairToPairId(1, 2), 2147483647ull * 1 + 2);
  EXPECT_EQ(ImagePairToPairId(7, 3), 2147483647ull * 3 + 7);
  const auto [a, b] = PairIdToImagePair(ImagePairToPairId(9, 4));
  EXPECT_EQ(a, 4u);
  EXPECT_EQ(b, 9u);
}

TEST(Database, WriteAndReadBackEverything) {
  TempDir dir;
  const std::string path = dir / "database.db";
  {
    Database db = Database::Create(path);
    db.BeginTransaction();
    EXPECT_EQ(db.WriteCamera(MakeCamera(4)), 4u);
    DatabaseImage with_prior{9, "b.png", 4, Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5),
                             Eigen::Vector3d(1, 2, 3)};
    DatabaseImage without_prior{2, "a.png", 4, std::nullopt, std::nullopt};
    EXPECT_EQ(db.WriteImage(with_prior), 9u);
    EXPECT_EQ(db.WriteImage(without_prior), 2u);
    std::vector<Keypoint> keypoints(3);
    for (int i = 0; i < 3; ++i) keypoints[i].x = 10.5f * i, keypoints[i].y = 3.25f * i;
    db.WriteKeypoints(9, keypoints);
    db.WriteKeypoints(2, {keypoints[0], keypoints[2]});
    db.WriteDescriptors(9, 3, 128, std::vector<uint8_t>(3 * 128, 7));
    // Given as (9, 2): stored as (2, 9) with the columns swapped, as COLMAP does.
    db.WriteMatches(9, 2, {{0, 1}, {2, 0}});
    TwoViewGeometry geometry;
    geometry.config = TwoViewConfig::kCalibrated;
    geometry.E << 0, -1, 0, 1, 0, 2, 0, -2, 0;
    geometry.F = 3 * geometry.E;
    geometry.H = Eigen::Matrix3d::Identity() * 2;
    geometry.qvec = Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()));
    geometry.tvec = Eigen::Vector3d(1, 0, 0);
    geometry.inlier_matches = {{0, 1}};
    db.WriteTwoViewGeometry(2, 9, geometry);
    db.EndTransaction();
  }
  const Database db = Database::Open(path);
  const std::vector<Camera> cameras = db.ReadAllCameras();
  ASSERT_EQ(cameras.size(), 1u);
  EXPECT_EQ(cameras[0].params, MakeCamera(4).params);
  EXPECT_EQ(cameras[0].model_id, CameraModelId::kOpenCV);
  const std::vector<DatabaseImage> images = db.ReadAllImages();
  ASSERT_EQ(images.size(), 2u);
  EXPECT_EQ(images[0].name, "a.png");
  EXPECT_FALSE(images[0].prior_cam_from_world_rotation.has_value());
  EXPECT_FALSE(images[0].prior_position_in_world.has_value());
  EXPECT_EQ(images[1].image_id, 9u);
  EXPECT_EQ(*images[1].prior_position_in_world, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(images[1].prior_cam_from_world_rotation->w(), 0.5, 1e-15);
  const std::vector<Keypoint> keypoints = db.ReadKeypoints(9);
  ASSERT_EQ(keypoints.size(), 3u);
  EXPECT_EQ(keypoints[2].x, 21.0f);
  EXPECT_EQ(keypoints[2].a11, 1.0f);
  EXPECT_EQ(db.NumKeypoints(), 5u);
  EXPECT_EQ(db.NumRows("descriptors"), 1u);
  const FeatureMatches forward = db.ReadMatches(9, 2);
  ASSERT_EQ(forward.size(), 2u);
  EXPECT_EQ(forward[1].point2D_idx1, 2u);
  EXPECT_EQ(forward[1].point2D_idx2, 0u);
  const FeatureMatches stored = db.ReadAllMatches().at(0).second;  // (2, 9) order on disk
  EXPECT_EQ(stored[1].point2D_idx1, 0u);
  EXPECT_EQ(stored[1].point2D_idx2, 2u);
  const auto geometries = db.ReadTwoViewGeometries();
  ASSERT_EQ(geometries.size(), 1u);
  const TwoViewGeometry& g = geometries[0].second;
  EXPECT_EQ(g.config, TwoViewConfig::kCalibrated);
  EXPECT_EQ(g.E(1, 2), 2.0);  // row-major on disk, read back as the same matrix
  EXPECT_EQ(g.F(2, 1), -6.0);
  EXPECT_NEAR(g.qvec.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()))), 0, 1e-15);
  EXPECT_EQ(g.inlier_matches.size(), 1u);
}

TEST(Database, SwappedTwoViewGeometryIsInverted) {
  TwoViewGeometry g;
  g.F << 1, 2, 3, 4, 5, 6, 7, 8, 10;
  g.H = g.F;
  g.qvec = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  g.tvec = Eigen::Vector3d(0.1, 0.2, 0.3);
  g.inlier_matches = {{4, 5}};
  const TwoViewGeometry inv = g.Inverted();
  EXPECT_EQ(inv.F, g.F.transpose());
  EXPECT_LT((inv.H * g.H - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  const Rigid3d cam2_from_cam1(g.qvec, g.tvec), cam1_from_cam2(inv.qvec, inv.tvec);
  EXPECT_LT(((cam1_from_cam2 * cam2_from_cam1).translation).norm(), 1e-12);
  EXPECT_EQ(inv.inlier_matches[0].point2D_idx1, 5u);
}

TEST(Database, HasColmapPragmas) {
  TempDir dir;
  { Database::Create(dir / "d.db"); }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "d.db").c_str(), &db), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA user_version;", -1, &stmt, nullptr);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(stmt, 0), 3800);
  sqlite3_finalize(stmt);
  sqlite3_prepare_v2(db, "PRAGMA journal_mode;", -1, &stmt, nullptr);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0)), "wal");
  sqlite3_finalize(stmt);
  sqlite3_close(db);
}

TEST(Database, CreateRefusesToOverwrite) {
  TempDir dir;
  std::ofstream(dir / "d.db") << "earlier output";
  EXPECT_THROW(Database::Create(dir / "d.db"), IoError);
}

TEST(Database, OpenNamesMissingTableOrColumn) {
  TempDir dir;
  const std::string path = dir / "d.db";
  { Database::Create(path); }
  ExecSql(path, "DROP TABLE two_view_geometries;");
  try {
    Database::Open(path);
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("table 'two_view_geometries' missing"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  const std::string path2 = dir / "e.db";
  ExecSql(path2, "CREATE TABLE cameras (camera_id INTEGER, model INTEGER);");
  EXPECT_THROW(Database::Open(path2), FormatError);
  std::ofstream(dir / "garbage.db") << "this is not an sqlite file at all, just text..........";
  EXPECT_THROW(Database::Open(dir / "garbage.db"), Error);
  EXPECT_THROW(Database::Open(dir / "missing.db"), IoError);
}

TEST(Database, CorruptBlobsAreFormatErrors) {
  TempDir dir;
  const std::string path = dir / "d.db";
  {
    Database db = Database::Create(path);
    db.WriteCamera(MakeCamera(1));
    db.WriteImage({1, "a.png", 1, std::nullopt, std::nullopt});
  }
  ExecSql(path, "INSERT INTO keypoints VALUES(1, 10, 6, x'00112233');");
  EXPECT_THROW(Database::Open(path).ReadKeypoints(1), FormatError);
  ExecSql(path, "UPDATE keypoints SET cols = 5;");
  EXPECT_THROW(Database::Open(path).ReadKeypoints(1), FormatError);
  ExecSql(path, "UPDATE cameras SET params = x'0011';");
  EXPECT_THROW(Database::Open(path).ReadAllCameras(), FormatError);
  ExecSql(path, "UPDATE cameras SET model = 42;");
  EXPECT_THROW(Database::Open(path).ReadAllCameras(), FormatError);
}

// Counts whose product wraps around to the blob's size: 2^61 + 1 keypoints of 2 float32 are
// "8 bytes" in 64-bit arithmetic. The reader must compare by division, never allocate for them.
TEST(Database, CountsThatWrapAroundAreFormatErrors) {
  TempDir dir;
  const std::string path = dir / "d.db";
  CreateWithTwoImages(path);
  ExecSql(path, "INSERT INTO keypoints VALUES(1, 2305843009213693953, 2, x'0000803f00000040');");
  try {
    Database::Open(path).ReadKeypoints(1);
    FAIL() << "no error";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("blob has 8 bytes, expected 2305843009213693953 x 2"), std::string::npos)
        << e.what();
  }
  // Matches: 2^61 + 1 pairs of uint32 are "8 bytes" too.
  ExecSql(path, "INSERT INTO matches VALUES(" + std::to_string(ImagePairToPairId(1, 2)) +
                    ", 2305843009213693953, 2, x'0000000001000000');");
  EXPECT_THROW(Database::Open(path).ReadMatches(1, 2), FormatError);
}

TEST(Database, ReadsTwoAndFourColumnKeypoints) {
  TempDir dir;
  const std::string path = dir / "d.db";
  CreateWithTwoImages(path);
  // Two float32 (x, y) = (1, 2); four float32 (x, y, scale 2, orientation 0).
  ExecSql(path, "INSERT INTO keypoints VALUES(1, 1, 2, x'0000803f00000040');");
  ExecSql(path, "INSERT INTO keypoints VALUES(2, 1, 4, x'0000803f000000400000004000000000');");
  const Database db = Database::Open(path);
  EXPECT_EQ(db.ReadKeypoints(1).at(0).y, 2.0f);
  EXPECT_EQ(db.ReadKeypoints(1).at(0).a11, 1.0f);
  EXPECT_EQ(db.ReadKeypoints(2).at(0).a11, 2.0f);
  EXPECT_EQ(db.ReadKeypoints(2).at(0).a22, 2.0f);
}

}  // namespace
}  // namespace lvba
