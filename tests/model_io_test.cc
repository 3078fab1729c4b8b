#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <set>

#include "colmap_io/model_binary.h"
#include "colmap_io/model_io.h"
#include "colmap_io/model_text.h"
#include "support/random_reconstruction.h"
#include "support/temp_dir.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
using testing::DescribeDifference;
using testing::MakeRandomReconstruction;
using testing::RandomReconstructionOptions;
using testing::TempDir;

std::string ReadBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}
void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// Message of the lvba::Error thrown by ReadModel, or "" when it succeeded.
std::string ReadModelError(const std::string& dir) {
  try {
    ReadModel(dir);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ModelIo, BinaryRoundTripIsExactForRandomModels) {
  for (uint32_t seed = 0; seed < 15; ++seed) {
    TempDir dir;
    const Reconstruction rec = MakeRandomReconstruction(seed);
    WriteModel(dir.path(), rec, ModelFormat::kBinary);
    EXPECT_FALSE(fs::exists(dir / "cameras.txt"));
    const Reconstruction back = ReadModel(dir.path());
    EXPECT_EQ(DescribeDifference(rec, back), "") << "seed " << seed;
  }
}

TEST(ModelIo, TextRoundTripIsExactForRandomModels) {
  for (uint32_t seed = 100; seed < 115; ++seed) {
    TempDir dir;
    const Reconstruction rec = MakeRandomReconstruction(seed);
    WriteModel(dir.path(), rec, ModelFormat::kText);
    EXPECT_FALSE(fs::exists(dir / "cameras.bin"));
    const Reconstruction back = ReadModel(dir.path());
    EXPECT_EQ(DescribeDifference(rec, back), "") << "seed " << seed;
  }
}

TEST(ModelIo, EveryCameraModelRoundTrips) {
  RandomReconstructionOptions options;
  options.num_cameras = 5;  // seed-rotated through all five models
  const Reconstruction rec = MakeRandomReconstruction(7, options);
  std::set<CameraModelId> models;
  for (const auto& [id, camera] : rec.Cameras()) models.insert(camera.model_id);
  ASSERT_EQ(models.size(), 5u);
  TempDir dir;
  WriteModel(dir.path(), rec, ModelFormat::kBoth);
  Reconstruction from_text, from_binary;
  ReadModelText(dir.path(), &from_text);
  ReadModelBinary(dir.path(), &from_binary);
  EXPECT_EQ(DescribeDifference(rec, from_text, false), "");
  EXPECT_EQ(DescribeDifference(rec, from_binary, false), "");
}

TEST(ModelIo, EmptyModelAndEmptyTracks) {
  TempDir dir;
  Reconstruction empty;
  WriteModel(dir.path(), empty);
  EXPECT_EQ(DescribeDifference(empty, ReadModel(dir.path())), "");
  RandomReconstructionOptions options;
  options.keypoints_per_image = 0;  // images with an empty POINTS2D line, points with no track
  const Reconstruction rec = MakeRandomReconstruction(3, options);
  WriteModel(dir.path(), rec, ModelFormat::kText);
  fs::remove(dir / "cameras.bin");  // force the text reader
  EXPECT_EQ(DescribeDifference(rec, ReadModel(dir.path())), "");
}

TEST(ModelIo, AcceptsColmapCommentsAndBlankLines) {
  TempDir dir;
  std::ofstream(dir / "cameras.txt") << "# Camera list\n\n1 PINHOLE 640 480 500 500 320 240\n";
  std::ofstream(dir / "images.txt")
      << "# Image list with two lines of data per image:\n"
      << "3 1 0 0 0 0.5 0 0 1 a.png\n"
      << "10 20 -1 30 40 7\n"
      << "\n"
      << "4 1 0 0 0 0 0 0 1 b.png\n"
      << "\n";
  std::ofstream(dir / "points3D.txt") << "# 3D point list\n7 1 2 3 255 0 10 0.5 3 1\n";
  const Reconstruction rec = ReadModel(dir.path());
  ASSERT_EQ(rec.Images().size(), 2u);
  EXPECT_EQ(rec.GetImage(3).points2D.size(), 2u);
  EXPECT_FALSE(rec.GetImage(3).points2D[0].HasPoint3D());
  EXPECT_EQ(rec.GetImage(3).points2D[1].point3D_id, 7u);
  EXPECT_TRUE(rec.GetImage(4).points2D.empty());
  EXPECT_EQ(rec.GetPoint3D(7).color[0], 255);
}

TEST(ModelIo, SideFilesCarryNormalsAndExposures) {
  TempDir dir;
  const Reconstruction rec = MakeRandomReconstruction(11);
  WriteModel(dir.path(), rec);
  EXPECT_TRUE(fs::exists(dir / "points3D_normals.txt"));
  EXPECT_TRUE(fs::exists(dir / "exposures.txt"));
  const std::map<std::string, double> exposures = ReadExposuresFile(dir / "exposures.txt");
  EXPECT_EQ(exposures.size(), rec.Images().size());
  // Without the side files the COLMAP content still reads; normals and exposures are defaulted.
  fs::remove(dir / "points3D_normals.txt");
  fs::remove(dir / "exposures.txt");
  const Reconstruction bare = ReadModel(dir.path());
  EXPECT_EQ(DescribeDifference(rec, bare, false), "");
  for (const auto& [id, point] : bare.Points3D()) EXPECT_FALSE(point.normal.has_value());
}

TEST(ModelIo, BadTextInputNamesFileAndLine) {
  TempDir dir;
  const Reconstruction rec = MakeRandomReconstruction(12);
  WriteModel(dir.path(), rec, ModelFormat::kText);
  const std::string cameras = ReadBytes(dir / "cameras.txt");

  std::ofstream(dir / "cameras.txt") << "1 PINHOLE 640 480 500 500 320\n";
  std::string error = ReadModelError(dir.path());
  EXPECT_NE(error.find("cameras.txt:1"), std::string::npos) << error;
  EXPECT_NE(error.find("needs 4 parameters"), std::string::npos) << error;

  std::ofstream(dir / "cameras.txt") << "# x\n1 FISHEYE_X 640 480 500 500 320 240\n";
  error = ReadModelError(dir.path());
  EXPECT_NE(error.find("cameras.txt:2"), std::string::npos) << error;
  EXPECT_NE(error.find("unknown camera model 'FISHEYE_X'"), std::string::npos) << error;

  WriteBytes(dir / "cameras.txt", cameras);
  std::ofstream(dir / "points3D.txt") << "1 0 0 0 1 2 3 0.5 4\n";
  error = ReadModelError(dir.path());
  EXPECT_NE(error.find("points3D.txt:1"), std::string::npos) << error;

  std::ofstream(dir / "points3D.txt") << "1 0 0 0 1 2 300 0.5\n";
  error = ReadModelError(dir.path());
  EXPECT_NE(error.find("B is not an integer"), std::string::npos) << error;

  std::ofstream(dir / "points3D.txt") << "";
  std::ofstream(dir / "images.txt") << "1 1 0 0 0 0 0 0 1\n\n";
  error = ReadModelError(dir.path());
  EXPECT_NE(error.find("images.txt:1: expected 10 fields"), std::string::npos) << error;

  std::ofstream(dir / "images.txt") << "1 1 0 0 0 0 0 0 1 a.png\n1 2 -1 3\n";
  error = ReadModelError(dir.path());
  EXPECT_NE(error.find("images.txt:2: POINTS2D must be triples"), std::string::npos) << error;

  std::ofstream(dir / "images.txt") << "1 1 0 0 0 0 0 0 99 a.png\n\n";
  error = ReadModelError(dir.path());
  EXPECT_NE(error.find("missing camera 99"), std::string::npos) << error;
}

TEST(ModelIo, MissingFolderOrFilesIsAnIoError) {
  TempDir dir;
  EXPECT_THROW(ReadModel(dir / "nope"), IoError);
  std::ofstream(dir / "cameras.bin") << "";
  EXPECT_THROW(ReadModel(dir.path()), IoError);
}

TEST(ModelIo, TruncatedBinaryFilesFailCleanlyAtEveryLength) {
  TempDir dir;
  RandomReconstructionOptions options;
  options.num_images = 3;
  options.num_points = 8;
  options.keypoints_per_image = 4;
  const Reconstruction rec = MakeRandomReconstruction(13, options);
  WriteModel(dir.path(), rec, ModelFormat::kBinary);
  for (const char* name : {"cameras.bin", "images.bin", "points3D.bin"}) {
    const std::string original = ReadBytes(dir / name);
    for (size_t length = 0; length < original.size(); ++length) {
      WriteBytes(dir / name, original.substr(0, length));
      const std::string error = ReadModelError(dir.path());
      ASSERT_NE(error, "") << name << " truncated to " << length << " bytes was accepted";
      ASSERT_NE(error.find(name), std::string::npos) << error;
    }
    WriteBytes(dir / name, original + "x");
    EXPECT_NE(ReadModelError(dir.path()).find("unexpected bytes"), std::string::npos);
    WriteBytes(dir / name, original);
  }
  EXPECT_EQ(ReadModelError(dir.path()), "");
}

// Fuzz-style: random byte corruptions of every file, in both formats. Each read must either
// throw lvba::Error or return a model whose references all resolve; never crash or hang.
TEST(ModelIo, GarbledFilesNeverCrashOrGivePartialModels) {
  TempDir dir;
  const Reconstruction rec = MakeRandomReconstruction(14);
  WriteModel(dir.path(), rec, ModelFormat::kBoth);
  std::mt19937 rng(99);
  int rejected = 0, accepted = 0;
  for (const char* name : {"cameras.bin", "images.bin", "points3D.bin", "cameras.txt",
                           "images.txt", "points3D.txt"}) {
    const bool binary = std::string(name).find(".bin") != std::string::npos;
    if (!binary) {  // move the .bin files away so the text reader is exercised
      for (const char* b : {"cameras.bin", "images.bin", "points3D.bin"}) {
        if (fs::exists(dir / b)) fs::rename(dir / b, dir / (std::string(b) + ".keep"));
      }
    }
    const std::string original = ReadBytes(dir / name);
    for (int trial = 0; trial < 150; ++trial) {
      std::string garbled = original;
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int f = 0; f < flips; ++f) {
        garbled[rng() % garbled.size()] = static_cast<char>(binary ? rng() % 256 : " -1x.#\n9"[rng() % 8]);
      }
      WriteBytes(dir / name, garbled);
      try {
        const Reconstruction back = ReadModel(dir.path());
        EXPECT_EQ(back.Validate(), "");
        ++accepted;
      } catch (const Error&) {
        ++rejected;
      }
    }
    WriteBytes(dir / name, original);
  }
  EXPECT_GT(rejected, 100);
  EXPECT_GT(accepted + rejected, 800);
}

TEST(AtomicFile, UncommittedWriteLeavesEarlierFileAndNoTemporary) {
  TempDir dir;
  const std::string path = dir / "out.txt";
  WriteBytes(path, "old");
  {
    AtomicFile file(path);
    file.stream() << "new, but the run fails before Commit()";
  }
  EXPECT_EQ(ReadBytes(path), "old");
  {
    AtomicFile file(path);
    file.stream() << "new";
    EXPECT_EQ(ReadBytes(path), "old");  // invisible until committed
    file.Commit();
  }
  EXPECT_EQ(ReadBytes(path), "new");
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  }
}

TEST(ModelIo, WriteIntoAFileInsteadOfAFolderIsAnIoError) {
  TempDir dir;
  WriteBytes(dir / "not_a_folder", "x");
  EXPECT_THROW(WriteModel(dir / "not_a_folder", MakeRandomReconstruction(16)), IoError);
  EXPECT_THROW(WriteModel(dir / "not_a_folder/sub", MakeRandomReconstruction(16)), IoError);
}

}  // namespace
}  // namespace lvba
