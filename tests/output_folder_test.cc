// What an output folder may be: missing, empty or an earlier output of the same command; anything
// else is refused (exit 2) unless --overwrite, and an input is never replaced. Unit tests of the
// rules, then every folder-writing command through the real binary.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "support/read_file.h"
#include "support/run_command.h"
#include "support/temp_dir.h"
#include "util/atomic_directory.h"
#include "util/output_folder.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
const std::string kLvba = LVBA_BINARY;

void WriteText(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << text;
}

using testing::ReadText;

TEST(OutputFolderRules, MissingEmptyAndOwnEarlierOutputAreAccepted) {
  testing::TempDir dir;
  EXPECT_NO_THROW(CheckOutputFolder(dir / "missing", {"run", false, {}}));
  fs::create_directories(dir / "empty");
  EXPECT_NO_THROW(CheckOutputFolder(dir / "empty", {"run", false, {}}));
  {
    AtomicDirectory out(dir / "earlier", {"run", false, {}});
    WriteText(out.path() + "/report.json", "{}");
    out.Commit();
  }
  EXPECT_EQ(OutputMarkerCommand(dir / "earlier"), "run");
  EXPECT_NO_THROW(CheckOutputFolder(dir / "earlier", {"run", false, {}}));
  // The swap replaces the earlier output whole.
  AtomicDirectory again(dir / "earlier", {"run", false, {}});
  again.Commit();
  EXPECT_FALSE(fs::exists(dir / "earlier/report.json"));
  EXPECT_EQ(OutputMarkerCommand(dir / "earlier"), "run");
}

TEST(OutputFolderRules, ForeignFoldersAndFilesAreRefusedUnlessOverwrite) {
  testing::TempDir dir;
  WriteText(dir / "notes/thesis.txt", "text");
  try {
    CheckOutputFolder(dir / "notes", {"run", false, {}});
    FAIL() << "a folder lvba did not write was accepted";
  } catch (const OutputFolderError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(dir / "notes"), std::string::npos) << message;
    EXPECT_NE(message.find("thesis.txt"), std::string::npos) << message;
    EXPECT_NE(message.find("--overwrite"), std::string::npos) << message;
  }
  EXPECT_NO_THROW(CheckOutputFolder(dir / "notes", {"run", true, {}}));
  // Another command's output is not this command's to replace.
  fs::create_directories(dir / "ba");
  WriteOutputMarker(dir / "ba", "lidar-ba");
  EXPECT_THROW(CheckOutputFolder(dir / "ba", {"run", false, {}}), OutputFolderError);
  // A marker of another format (a JSON file of the same name that is not ours) is no marker.
  WriteText(dir / "fake/.lvba-output.json", "{\"command\": \"run\"}");
  EXPECT_THROW(CheckOutputFolder(dir / "fake", {"run", false, {}}), OutputFolderError);
  WriteText(dir / "file", "a file");
  EXPECT_THROW(CheckOutputFolder(dir / "file", {"run", true, {}}), OutputFolderError);
  // Nothing was removed by any refusal.
  EXPECT_EQ(ReadText(dir / "notes/thesis.txt"), "text");
  EXPECT_EQ(ReadText(dir / "file"), "a file");
}

TEST(OutputFolderRules, AnInputIsNeverReplacedEvenWithOverwrite) {
  testing::TempDir dir;
  WriteText(dir / "parent/ds/images/0.png", "image");
  fs::create_directories(dir / "parent/ds_link_target");
  for (const std::string& out : {dir / "parent/ds", dir / "parent", dir / "parent/ds/", dir / "parent/ds/../ds"}) {
    EXPECT_THROW(CheckOutputFolder(out, {"run", true, {dir / "parent/ds"}}), OutputFolderError) << out;
  }
  // A link to the dataset is the dataset.
  fs::create_directory_symlink(dir / "parent/ds", dir / "link");
  EXPECT_THROW(CheckOutputFolder(dir / "link", {"run", true, {dir / "parent/ds"}}), OutputFolderError);
  // Inside the dataset, beside it, or a folder whose name only starts like it: fine.
  EXPECT_NO_THROW(CheckOutputFolder(dir / "parent/ds/out", {"run", false, {dir / "parent/ds"}}));
  EXPECT_NO_THROW(CheckOutputFolder(dir / "parent/d", {"run", false, {dir / "parent/ds"}}));
  EXPECT_NO_THROW(CheckOutputFolder(dir / "parent/ds_link_target", {"run", true, {dir / "parent/ds"}}));
  // Commit checks again: a folder that filled up while the output was being built is kept.
  AtomicDirectory out(dir / "later", {"run", false, {}});
  WriteText(dir / "later/notes.txt", "written while the run was going");
  EXPECT_THROW(out.Commit(), OutputFolderError);
  EXPECT_EQ(ReadText(dir / "later/notes.txt"), "written while the run was going");
}

// Every command that writes a folder, through the binary, on one small simulated recording.
class OutputFolderCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    const auto sim = testing::RunCommand(kLvba + " simulate --out " + *dir_ / "parent/ds" +
                                         " --frames 6 --width 64 --height 48");
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
    const auto model = testing::RunCommand(kLvba + " model-from-poses --dataset " + Ds() + " --out " + *dir_ / "model");
    ASSERT_EQ(model.exit_code, 0) << model.output;
    const auto plan = testing::RunCommand(kLvba + " chunk-plan --dataset " + Ds() + " --chunk 4 --overlap 2 --no-keyframes --out " +
                                          *dir_ / "plan");
    ASSERT_EQ(plan.exit_code, 0) << plan.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Ds() { return *dir_ / "parent/ds"; }
  static std::string DatasetFlags() { return " --dataset " + Ds() + " --no-keyframes"; }

  // `lvba CMD ARGS --out OUT`, for every folder-writing command.
  static std::vector<std::pair<std::string, std::string>> Commands() {
    const std::string d = DatasetFlags();
    return {
        {"run", d},
        {"run --chunk 4 --overlap 2", d},
        {"demo --frames 4", ""},
        {"lidar-ba", d},
        {"eval", d},
        {"export-colmap-pcd", d},
        {"import-colmap-pcd", d + " --model " + *dir_ / "model"},
        {"model-from-poses", d},
        {"align-model", d + " --model " + *dir_ / "model"},
        {"convert-model", " --input " + *dir_ / "model"},
        {"merge-chunks", " --plan " + *dir_ / "plan"},
        {"chunk-plan", d + " --chunk 4 --overlap 2"},
        {"simulate", " --frames 3 --width 32 --height 24"},
    };
  }
  static std::string OutFlag(const std::string& command) { return command == "convert-model" ? " --output " : " --out "; }

  static testing::TempDir* dir_;
};
testing::TempDir* OutputFolderCli::dir_ = nullptr;

TEST_F(OutputFolderCli, EveryCommandRefusesAFolderItDidNotWrite) {
  for (const auto& [command, args] : Commands()) {
    SCOPED_TRACE(command);
    const std::string out = *dir_ / "notes";
    WriteText(out + "/thesis.txt", "text");
    const auto r = testing::RunCommand(kLvba + " " + command + args + OutFlag(command) + out);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("lvba: error: " + out + ": refusing to replace it"), std::string::npos) << r.output;
    EXPECT_EQ(ReadText(out + "/thesis.txt"), "text");
    EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator()), 1) << "something was added";
  }
}

TEST_F(OutputFolderCli, EveryCommandRefusesToReplaceItsInputsEvenWithOverwrite) {
  // OUT is the dataset or its parent, or the model / plan being read.
  std::vector<std::pair<std::string, std::string>> cases;
  for (const auto& [command, args] : Commands()) {
    if (args.find("--dataset") != std::string::npos) {
      cases.push_back({command + args, Ds()});
      cases.push_back({command + args, *dir_ / "parent"});
    }
  }
  cases.push_back({"convert-model --input " + *dir_ / "model", *dir_ / "model"});
  cases.push_back({"align-model" + DatasetFlags() + " --model " + *dir_ / "model", *dir_ / "model"});
  cases.push_back({"import-colmap-pcd" + DatasetFlags() + " --model " + *dir_ / "model", dir_->path()});
  cases.push_back({"eval" + DatasetFlags() + " --model " + *dir_ / "model", *dir_ / "model"});
  cases.push_back({"merge-chunks --plan " + *dir_ / "plan", *dir_ / "plan"});
  cases.push_back({"run --config " + *dir_ / "cfg/run.yaml" + DatasetFlags(), *dir_ / "cfg"});
  fs::create_directories(*dir_ / "cfg");
  ASSERT_EQ(testing::RunCommand(kLvba + " default-config > " + *dir_ / "cfg/run.yaml").exit_code, 0);
  const std::string listing_before = ReadText(Ds() + "/camera/images.txt") + ReadText(*dir_ / "model/images.txt");
  for (const auto& [command_args, out] : cases) {
    SCOPED_TRACE(command_args + " --out " + out);
    const std::string command = command_args.substr(0, command_args.find(' '));
    const auto r = testing::RunCommand(kLvba + " " + command_args + OutFlag(command) + out + " --overwrite");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("which this command reads"), std::string::npos) << r.output;
  }
  // The recording, the model and the plan are all still there.
  EXPECT_EQ(ReadText(Ds() + "/camera/images.txt") + ReadText(*dir_ / "model/images.txt"), listing_before);
  EXPECT_TRUE(fs::is_regular_file(*dir_ / "plan/plan.json"));
  EXPECT_TRUE(fs::is_regular_file(*dir_ / "cfg/run.yaml"));
}

TEST_F(OutputFolderCli, OverwriteReplacesAForeignFolderAndAnEarlierOutputIsReplacedWithoutIt) {
  const std::string out = *dir_ / "replaced";
  WriteText(out + "/thesis.txt", "text");
  const std::string cmd = kLvba + " model-from-poses" + DatasetFlags() + " --out " + out;
  auto r = testing::RunCommand(cmd + " --overwrite");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out + "/thesis.txt"));
  EXPECT_TRUE(fs::is_regular_file(out + "/images.bin"));
  EXPECT_EQ(OutputMarkerCommand(out), "model-from-poses");
  r = testing::RunCommand(cmd);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // Another command may not take it over without --overwrite.
  r = testing::RunCommand(kLvba + " convert-model --input " + *dir_ / "model" + " --output " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("holds the output of `lvba model-from-poses`"), std::string::npos) << r.output;
}

TEST_F(OutputFolderCli, AnEvalDumpInsideOutSurvivesTheSwap) {
  const std::string out = *dir_ / "eval_with_dump";
  for (int k = 0; k < 2; ++k) {
    const auto r = testing::RunCommand(kLvba + " eval" + DatasetFlags() + " --out " + out + " --dump " + out + "/dump");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(fs::is_regular_file(out + "/report.json"));
    EXPECT_TRUE(fs::is_regular_file(out + "/dump/psnr_per_frame.svg"));
  }
}

TEST_F(OutputFolderCli, EveryCommandReplacesItsOwnEarlierOutput) {
  // The cheap commands twice each (the run's rerun is covered by the run tests).
  for (const auto& [command, args] : Commands()) {
    if (command.rfind("run", 0) == 0 || command.rfind("demo", 0) == 0 || command == "merge-chunks") continue;
    SCOPED_TRACE(command);
    const std::string out = *dir_ / ("again_" + command);
    for (int k = 0; k < 2; ++k) {
      const auto r = testing::RunCommand(kLvba + " " + command + args + OutFlag(command) + out);
      ASSERT_EQ(r.exit_code, 0) << r.output;
      EXPECT_EQ(OutputMarkerCommand(out), command.substr(0, command.find(' ')));
    }
  }
}

}  // namespace
}  // namespace lvba
