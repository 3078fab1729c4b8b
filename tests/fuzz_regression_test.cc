// The fuzz targets in every build: each target must answer its seeds, every input that
// libFuzzer once found crashing (tests/fuzz/regressions/TARGET/, kept as regression inputs) and a
// fixed set of mutations of the seeds with either a result or an lvba::Error, nothing else.
// scripts/fuzz.sh runs the same targets under libFuzzer for as long as one likes.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "fuzz/fuzz_targets.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::vector<std::string> FilesIn(const std::string& dir) {
  std::vector<std::string> files;
  if (!fs::is_directory(dir)) return files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(Slurp(e.path()));
  return files;
}

bool Feed(const fuzz::Target& target, const std::string& bytes) {
  return target.run(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

class FuzzRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzRegression, SeedsRegressionInputsAndMutationsEndCleanly) {
  const fuzz::Target& target = fuzz::TargetNamed(GetParam());
  testing::TempDir dir;
  fuzz::WriteSeeds(target.name, dir / "seeds");
  const std::vector<std::string> seeds = FilesIn(dir / "seeds");
  ASSERT_GE(seeds.size(), 3u);
  for (const std::string& s : seeds) EXPECT_TRUE(Feed(target, s)) << "a seed is not a valid file: " << s.substr(0, 200);
  for (const std::string& s : FilesIn(std::string(LVBA_SOURCE_DIR) + "/tests/fuzz/regressions/" + target.name)) {
    Feed(target, s);
  }
  // The mutations libFuzzer starts with: flipped bytes, truncation, duplicated and inserted runs.
  std::mt19937 rng(17);
  int accepted = 0, rejected = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    std::string m = seeds[rng() % seeds.size()];
    switch (rng() % 4) {
      case 0:
        for (int k = 0; k < 1 + static_cast<int>(rng() % 4); ++k) {
          m[1 + rng() % (m.size() - 1)] = static_cast<char>(rng());
        }
        break;
      case 1:
        m.resize(1 + rng() % m.size());
        break;
      case 2: {
        const size_t at = 1 + rng() % (m.size() - 1);
        m.insert(at, m.substr(at, rng() % 16));
        break;
      }
      default: {
        const size_t at = 1 + rng() % (m.size() - 1);
        const char* tokens[] = {"-1", "nan", "1e308", "4294967295", " ", "\n", "\t", "99999999999"};
        m.insert(at, tokens[rng() % 8]);
      }
    }
    ++(Feed(target, m) ? accepted : rejected);
  }
  // Both answers occur: the mutations reach the parsers' checks, not only the first byte.
  EXPECT_GT(accepted, 0);
  EXPECT_GT(rejected, 100);
}

INSTANTIATE_TEST_SUITE_P(AllTargets, FuzzRegression,
                         ::testing::Values("colmap_binary", "colmap_text", "scans", "folder_format", "ros_messages",
                                           "chunk_plan", "chunk_report"));

}  // namespace
}  // namespace lvba
