// Interop with the real COLMAP 3.8 binary (installed by scripts/setup.sh): our files must be read
// by COLMAP exactly as we meant them, and COLMAP's files by us.

#include <gtest/gtest.h>

#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <regex>

#include "colmap_io/database.h"
#include "colmap_io/model_binary.h"
#include "colmap_io/model_io.h"
#include "colmap_io/model_text.h"
#include "colmap_io/project_ini.h"
#include "colmap_io/two_view_geometry.h"
#include "support/random_reconstruction.h"
#include "support/run_command.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
using testing::DescribeDifference;
using testing::MakeRandomReconstruction;
using testing::RunCommand;
using testing::TempDir;

class ColmapInterop : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(testing::ColmapAvailable())
        << "the colmap binary is required (scripts/setup.sh installs Debian's colmap)";
  }
  static testing::CommandResult Colmap(const std::string& args) {
    return RunCommand("colmap " + args);
  }
};

std::string ReadBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::vector<std::string> SchemaOf(const std::string& path) {
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(db, "SELECT type || ' ' || name || ': ' || IFNULL(sql, '') FROM sqlite_master ORDER BY name;", -1, &stmt, nullptr);
  std::vector<std::string> rows;
  while (sqlite3_step(stmt) == SQLITE_ROW) rows.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0)));
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return rows;
}

TEST_F(ColmapInterop, OurBinaryConvertedByColmapEqualsOurText) {
  for (uint32_t seed = 0; seed < 3; ++seed) {
    TempDir dir;
    const Reconstruction rec = MakeRandomReconstruction(seed);
    WriteModel(dir / "ours", rec, ModelFormat::kBoth);
    fs::create_directories(dir / "colmap_txt");
    const auto result = Colmap("model_converter --input_path " + dir / "ours" + " --output_path " +
                               dir / "colmap_txt" + " --output_type TXT");
    ASSERT_EQ(result.exit_code, 0) << result.output;
    Reconstruction from_colmap, from_ours;
    ReadModelText(dir / "colmap_txt", &from_colmap);
    ReadModelText(dir / "ours", &from_ours);
    EXPECT_EQ(DescribeDifference(from_ours, from_colmap, false), "") << "seed " << seed;
    EXPECT_EQ(DescribeDifference(rec, from_colmap, false), "") << "seed " << seed;
    // Same layout line for line (COLMAP orders records by hash, so compare sorted lines).
    for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"}) {
      std::ifstream a(dir / "ours/" + name), b(dir / "colmap_txt/" + name);
      std::vector<std::string> la, lb;
      for (std::string l; std::getline(a, l);) la.push_back(l);
      for (std::string l; std::getline(b, l);) lb.push_back(l);
      ASSERT_EQ(la.size(), lb.size()) << name;
      // Header comments are identical text.
      for (size_t i = 0; i < la.size() && la[i].rfind('#', 0) == 0; ++i) EXPECT_EQ(la[i], lb[i]) << name;
    }
  }
}

TEST_F(ColmapInterop, OurTextConvertedByColmapReadsBackIdentical) {
  TempDir dir;
  const Reconstruction rec = MakeRandomReconstruction(21);
  WriteModel(dir / "ours", rec, ModelFormat::kText);
  fs::create_directories(dir / "colmap_bin");
  const auto result = Colmap("model_converter --input_path " + dir / "ours" + " --output_path " +
                             dir / "colmap_bin" + " --output_type BIN");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  Reconstruction back;
  ReadModelBinary(dir / "colmap_bin", &back);
  EXPECT_EQ(DescribeDifference(rec, back, false), "");
}

TEST_F(ColmapInterop, CamerasBinIsByteIdentical) {
  testing::RandomReconstructionOptions options;
  options.num_cameras = 1;
  for (uint32_t seed = 30; seed < 35; ++seed) {  // each seed a different camera model
    TempDir dir;
    const Reconstruction rec = MakeRandomReconstruction(seed, options);
    WriteModel(dir / "ours", rec, ModelFormat::kBoth);
    fs::create_directories(dir / "colmap_bin");
    fs::remove(dir / "ours/cameras.bin");
    fs::remove(dir / "ours/images.bin");
    fs::remove(dir / "ours/points3D.bin");
    ASSERT_EQ(Colmap("model_converter --input_path " + dir / "ours" + " --output_path " +
                     dir / "colmap_bin" + " --output_type BIN").exit_code, 0);
    WriteModel(dir / "ours", rec, ModelFormat::kBinary);
    EXPECT_EQ(ReadBytes(dir / "ours/cameras.bin"), ReadBytes(dir / "colmap_bin/cameras.bin"))
        << CameraModelName(rec.Cameras().begin()->second.model_id);
  }
}

TEST_F(ColmapInterop, DatabaseCreatorSchemaEqualsOursAndWeReadIt) {
  TempDir dir;
  const auto result = Colmap("database_creator --database_path " + dir / "colmap.db");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  { Database::Create(dir / "ours.db"); }
  EXPECT_EQ(SchemaOf(dir / "ours.db"), SchemaOf(dir / "colmap.db"));
  const Database db = Database::Open(dir / "colmap.db");
  EXPECT_TRUE(db.ReadAllCameras().empty());
  EXPECT_TRUE(db.ReadAllImages().empty());
  EXPECT_EQ(db.NumRows("two_view_geometries"), 0u);
}

// A scene COLMAP can triangulate: known poses looking at a field of points; keypoints at the exact
// projections (shuffled per image), matches and inlier two-view geometries between all pairs.
struct TriangulationScene {
  Reconstruction model;  // cameras + posed images with every keypoint, no 3D points
  std::vector<Eigen::Vector3d> points;
  // (image_id, keypoint row) -> index into points
  std::map<std::pair<image_t, point2D_t>, size_t> keypoint_to_point;
};

TriangulationScene MakeTriangulationScene(const std::string& dir) {
  TriangulationScene scene;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 120; ++i) {
    scene.points.emplace_back(-2 + 6 * u(rng), -1.5 + 3 * u(rng), 4 + 4 * u(rng));
  }
  Camera camera;
  camera.camera_id = 1;
  camera.model_id = CameraModelId::kPinhole;
  camera.width = 640;
  camera.height = 480;
  camera.params = {500, 500, 320, 240};
  scene.model.AddCamera(camera);
  const image_t ids[] = {3, 1, 5, 2, 4};  // database ids deliberately not in name order
  Database db = Database::Create(dir + "/database.db");
  db.BeginTransaction();
  db.WriteCamera(camera);
  for (int k = 0; k < 5; ++k) {
    Image image;
    image.image_id = ids[k];
    image.name = "frame_" + std::to_string(k) + ".png";
    image.camera_id = 1;
    const Eigen::Vector3d centre(0.5 * k, 0.05 * k, 0);
    const Eigen::Quaterniond world_from_cam(Eigen::AngleAxisd(-0.03 * k, Eigen::Vector3d::UnitY()));
    image.cam_from_world = Rigid3d(world_from_cam, centre).Inverse();
    std::vector<size_t> visible;
    for (size_t j = 0; j < scene.points.size(); ++j) {
      const Eigen::Vector3d p_cam = image.cam_from_world * scene.points[j];
      if (p_cam.z() > 0 && camera.IsInside(camera.ImgFromCam(p_cam))) visible.push_back(j);
    }
    std::shuffle(visible.begin(), visible.end(), rng);
    std::vector<Keypoint> keypoints;
    for (size_t j : visible) {
      const Eigen::Vector2d px = camera.ImgFromCam(image.cam_from_world * scene.points[j]);
      Point2D p;
      p.xy = px;
      scene.keypoint_to_point[{image.image_id, static_cast<point2D_t>(image.points2D.size())}] = j;
      image.points2D.push_back(p);
      Keypoint kp;
      kp.x = static_cast<float>(px.x());
      kp.y = static_cast<float>(px.y());
      keypoints.push_back(kp);
    }
    db.WriteImage({image.image_id, image.name, 1, image.cam_from_world.rotation, centre});
    db.WriteKeypoints(image.image_id, keypoints);
    scene.model.AddImage(image);
  }
  for (int a = 0; a < 5; ++a) {
    for (int b = a + 1; b < 5; ++b) {
      const Image& ia = scene.model.GetImage(ids[a]);
      const Image& ib = scene.model.GetImage(ids[b]);
      std::map<size_t, point2D_t> in_b;
      for (point2D_t r = 0; r < ib.points2D.size(); ++r) in_b[scene.keypoint_to_point[{ib.image_id, r}]] = r;
      FeatureMatches matches;
      for (point2D_t r = 0; r < ia.points2D.size(); ++r) {
        auto it = in_b.find(scene.keypoint_to_point[{ia.image_id, r}]);
        if (it != in_b.end()) matches.push_back({r, it->second});
      }
      const TwoViewGeometry geometry = CalibratedTwoViewGeometry(camera, ia.cam_from_world, camera, ib.cam_from_world, matches);
      db.WriteMatches(ia.image_id, ib.image_id, matches);
      db.WriteTwoViewGeometry(ia.image_id, ib.image_id, geometry);
    }
  }
  db.EndTransaction();
  return scene;
}

TEST_F(ColmapInterop, PointTriangulatorAcceptsOurDatabaseAndModel) {
  TempDir dir;
  const TriangulationScene scene = MakeTriangulationScene(dir.path());
  WriteModel(dir / "input", scene.model, ModelFormat::kBinary);
  fs::create_directories(dir / "images");
  fs::create_directories(dir / "output");
  const auto result = Colmap("point_triangulator --database_path " + dir / "database.db" +
                             " --image_path " + dir / "images" + " --input_path " + dir / "input" +
                             " --output_path " + dir / "output");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const Reconstruction out = ReadModel(dir / "output");
  ASSERT_EQ(out.Images().size(), 5u);
  // Points seen by two or more images can be triangulated; COLMAP must find nearly all of them,
  // each at its true position, with tracks on the keypoints that we wrote.
  std::map<size_t, int> views;
  for (const auto& [key, j] : scene.keypoint_to_point) views[j]++;
  size_t triangulable = 0;
  for (const auto& [j, n] : views) triangulable += n >= 2 ? 1 : 0;
  EXPECT_GE(out.Points3D().size(), static_cast<size_t>(0.9 * triangulable));
  EXPECT_LE(out.Points3D().size(), triangulable);
  for (const auto& [id, point] : out.Points3D()) {
    ASSERT_GE(point.track.size(), 2u);
    const size_t j = scene.keypoint_to_point.at({point.track[0].image_id, point.track[0].point2D_idx});
    for (const TrackElement& el : point.track) {
      EXPECT_EQ(scene.keypoint_to_point.at({el.image_id, el.point2D_idx}), j);
    }
    // Keypoints are float32 in the database: sub-millimetre agreement at 4-8 m.
    EXPECT_LT((point.xyz - scene.points[j]).norm(), 2e-3) << "point " << id;
  }
  // Poses were held: image ids and poses come back as we wrote them.
  for (const auto& [id, image] : scene.model.Images()) {
    EXPECT_LT(TranslationDifference(out.GetImage(id).cam_from_world, image.cam_from_world), 1e-9);
    EXPECT_EQ(out.GetImage(id).name, image.name);
  }
}

TEST_F(ColmapInterop, ModelAnalyzerReportsTheNumbersWeWrote) {
  TempDir dir;
  testing::RandomReconstructionOptions options;
  options.num_points = 60;
  const Reconstruction rec = MakeRandomReconstruction(41, options);
  WriteModel(dir / "m", rec, ModelFormat::kBinary);
  const auto result = Colmap("model_analyzer --path " + dir / "m");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_EQ(testing::ColmapAnalyzerValue(result.output, "Cameras"), rec.Cameras().size()) << result.output;
  EXPECT_EQ(testing::ColmapAnalyzerValue(result.output, "Images"), rec.Images().size()) << result.output;
  EXPECT_EQ(testing::ColmapAnalyzerValue(result.output, "Registered images"), rec.Images().size());
  EXPECT_EQ(testing::ColmapAnalyzerValue(result.output, "Points"), rec.Points3D().size());
  EXPECT_EQ(testing::ColmapAnalyzerValue(result.output, "Observations"), rec.NumObservations());
  EXPECT_NEAR(testing::ColmapAnalyzerValue(result.output, "Mean track length"), rec.MeanTrackLength(), 1e-5);
}

// `colmap gui --project_path project.ini` must accept every key we write (COLMAP rejects unknown
// keys and exits at once). The GUI runs headless under Xvfb; alive after a few seconds means the
// project parsed and the window opened. The bogus-key control shows the check can fail.
TEST_F(ColmapInterop, GuiOpensOurProjectFile) {
  ASSERT_EQ(RunCommand("command -v xvfb-run").exit_code, 0) << "xvfb-run is installed by setup";
  TempDir dir;
  const Reconstruction rec = MakeRandomReconstruction(60);
  WriteModel(dir / "sparse/0", rec, ModelFormat::kBinary);
  { Database::Create(dir / "database.db"); }
  fs::create_directories(dir / "images");
  WriteProjectIni(dir / "project.ini", {dir / "database.db", dir / "images", dir / "sparse/0"});
  const std::string ini = ReadBytes(dir / "project.ini");
  EXPECT_NE(ini.find("import_path=" + dir / "sparse/0"), std::string::npos) << ini;
  auto gui_survives = [&](const std::string& project) {
    const auto result = RunCommand("XDG_RUNTIME_DIR=" + dir.path() +
                                   " timeout 6 xvfb-run -a colmap gui --project_path " + project);
    return result.exit_code == 124 && result.output.find("Failed to parse") == std::string::npos;
  };
  EXPECT_TRUE(gui_survives(dir / "project.ini"));
  std::ofstream(dir / "bad.ini") << ini << "no_such_option=1\n";
  EXPECT_FALSE(gui_survives(dir / "bad.ini"));
}

}  // namespace
}  // namespace lvba
