// What a stopped, crowded or starved `lvba run` leaves: SIGTERM or SIGINT during each stage leaves
// the earlier output as it was and no temporary behind, and the process ends by that signal; a
// chunked run stopped half-way resumes with its finished chunks, also when its commit fails; a
// second run into the same OUT is refused while the first works; a full disk during the outputs is
// a clean error.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <thread>
#include <vector>

#include "support/folder_snapshot.h"
#include "support/read_file.h"
#include "support/run_command.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
const std::string kLvba = LVBA_BINARY;

// `lvba ARGS` as a child whose stderr is read line by line.
class LvbaProcess {
 public:
  explicit LvbaProcess(const std::vector<std::string>& args) {
    int fds[2];
    if (::pipe(fds) != 0) return;
    std::vector<std::string> argv = {kLvba};
    argv.insert(argv.end(), args.begin(), args.end());
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], STDERR_FILENO);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, STDOUT_FILENO);
      ::close(fds[0]);
      std::vector<char*> c;
      for (std::string& a : argv) c.push_back(a.data());
      c.push_back(nullptr);
      ::execv(c[0], c.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    stderr_ = ::fdopen(fds[0], "r");
  }
  ~LvbaProcess() {
    if (pid_ > 0 && status_ < 0) {
      ::kill(pid_, SIGKILL);
      Wait();
    }
    if (stderr_ != nullptr) std::fclose(stderr_);
  }

  // Reads stderr until a line contains `text`; false at end of output.
  bool WaitForLine(const std::string& text) {
    char* line = nullptr;
    size_t size = 0;
    bool found = false;
    while (!found && ::getline(&line, &size, stderr_) >= 0) {
      output_ += line;
      found = std::string(line).find(text) != std::string::npos;
    }
    std::free(line);
    return found;
  }
  void Signal(int signal) const { ::kill(pid_, signal); }
  // The wait status; stderr is read to its end first.
  int Wait() {
    WaitForLine("\x01never");
    if (status_ < 0) ::waitpid(pid_, &status_, 0);
    return status_;
  }
  const std::string& output() const { return output_; }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  FILE* stderr_ = nullptr;
  std::string output_;
  int status_ = -1;
};


class RunSignals : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    const auto sim = testing::RunCommand(kLvba + " simulate --out " + *dir_ / "sim" +
                                         " --frames 10 --width 320 --height 240 --pose-noise 0.05,0.5 --seed 9");
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::vector<std::string> RunArgs(const std::string& out) {
    return {"run", "--dataset", *dir_ / "sim", "--no-keyframes", "--threads", "2", "--out", out};
  }
  static testing::TempDir* dir_;
};

testing::TempDir* RunSignals::dir_ = nullptr;

TEST_F(RunSignals, ASignalInAnyStageLeavesTheEarlierOutputAndNoTemporaries) {
  testing::TempDir work;
  const std::string out = work / "out";
  // The earlier output differs from what these runs would write (no visual stage), so a replaced
  // or half-replaced OUT shows.
  std::vector<std::string> earlier = RunArgs(out);
  earlier.push_back("--skip-visual-ba");
  LvbaProcess first(earlier);
  ASSERT_EQ(first.Wait(), 0) << first.output();
  const auto before = testing::FolderSnapshot(out);
  ASSERT_FALSE(before.empty());
  const char* stages[] = {"evaluate input poses: start", "lidar stage: start", "lidar ba: outer iterations",
                          "visual stage: start", "visual ba: level", "map alignment: start",
                          "alignment: shots aligned", "write outputs: start", "outputs: depth images"};
  for (const int signal : {SIGTERM, SIGINT}) {
    for (const char* stage : stages) {
      SCOPED_TRACE(std::string(stage) + (signal == SIGTERM ? " SIGTERM" : " SIGINT"));
      LvbaProcess run(RunArgs(out));
      ASSERT_TRUE(run.WaitForLine(stage)) << "the run never reached the stage:\n" << run.output();
      run.Signal(signal);
      const int status = run.Wait();
      // The run may have published its output just before the signal came: then the output is whole.
      const bool published = run.output().find("outputs: 10 images") != std::string::npos;
      EXPECT_TRUE((WIFSIGNALED(status) && WTERMSIG(status) == signal) || (published && WIFEXITED(status)))
          << "status " << status << ":\n" << run.output();
      if (!published) {
        EXPECT_TRUE(testing::FolderSnapshot(out) == before) << "the earlier output changed:\n" << run.output();
        EXPECT_NE(run.output().find("outputs being written were removed"), std::string::npos) << run.output();
      }
      for (const std::string& left : testing::TemporariesBelow(work.path())) ADD_FAILURE() << "left behind: " << left;
    }
  }
}

// SIGTERM to the parent of a chunked run: its chunk jobs stop with it, the finished chunks stay
// beside OUT, and the next run keeps them. A commit that fails (OUT taken by something else
// meanwhile) keeps them too.
TEST_F(RunSignals, AChunkedRunStoppedOrRefusedAtCommitResumes) {
  testing::TempDir work;
  const std::string out = work / "out";
  std::vector<std::string> args = RunArgs(out);
  for (const char* a : {"--chunk", "5", "--overlap", "2", "--jobs", "1", "--no-eval"}) args.push_back(a);
  {
    LvbaProcess run(args);
    ASSERT_TRUE(run.WaitForLine("chunks: runs: 1/")) << run.output();
    run.Signal(SIGTERM);
    const int status = run.Wait();
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << run.output();
  }
  // The chunk job that was running ends with its parent (it removes its own temporaries).
  for (int i = 0; i < 100 && !testing::TemporariesBelow(work.path()).empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (const std::string& left : testing::TemporariesBelow(work.path())) ADD_FAILURE() << "left behind: " << left;
  EXPECT_FALSE(fs::exists(out));
  ASSERT_TRUE(fs::exists(out + ".chunks/run_000.done"));

  // Something else takes OUT while the run works: the commit is refused, the chunks stay.
  {
    LvbaProcess run(args);
    ASSERT_TRUE(run.WaitForLine("kept from")) << run.output();
    fs::create_directories(out);
    testing::RunCommand("echo mine > " + out + "/thesis.txt");
    const int status = run.Wait();
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << run.output();
    EXPECT_NE(run.output().find("refusing to replace it"), std::string::npos) << run.output();
  }
  EXPECT_EQ(testing::ReadText(out + "/thesis.txt"), "mine\n");
  size_t done = 0;
  for (const auto& e : fs::directory_iterator(out + ".chunks")) done += e.path().extension() == ".done" ? 1 : 0;
  EXPECT_EQ(done, 3u) << "the finished chunks were lost with the refused commit";
  fs::remove_all(out);

  LvbaProcess resumed(args);
  ASSERT_EQ(resumed.Wait(), 0) << resumed.output();
  EXPECT_NE(resumed.output().find("chunks: 3 of 3 kept"), std::string::npos) << resumed.output();
  EXPECT_TRUE(fs::exists(out + "/chunks/run_002/report.json"));
  EXPECT_FALSE(fs::exists(out + ".chunks"));
}

TEST_F(RunSignals, ASecondRunIntoTheSameOutputIsRefusedWhileTheFirstWorks) {
  testing::TempDir work;
  const std::string out = work / "out";
  LvbaProcess first(RunArgs(out));
  ASSERT_TRUE(first.WaitForLine("lidar stage: start")) << first.output();
  ASSERT_TRUE(fs::exists(out + ".lock"));
  LvbaProcess second(RunArgs(out));
  const int status = second.Wait();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << second.output();
  EXPECT_NE(second.output().find("another lvba (pid " + std::to_string(first.pid()) + ") is writing this output"),
            std::string::npos)
      << second.output();
  EXPECT_EQ(first.Wait(), 0) << first.output();
  EXPECT_TRUE(fs::is_regular_file(out + "/report.json"));
  EXPECT_FALSE(fs::exists(out + ".lock"));
}

// A real full disk: a small tmpfs holds one output but not a second beside it.
TEST_F(RunSignals, AFullDiskDuringTheOutputsIsACleanError) {
  testing::TempDir work;
  const std::string disk = work / "disk";
  fs::create_directories(disk);
  if (::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=14m") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root): " << std::strerror(errno);
  }
  struct Unmount {
    std::string path;
    ~Unmount() { ::umount2(path.c_str(), MNT_DETACH); }
  } unmount{disk};
  const std::string out = disk + "/out";
  LvbaProcess first(RunArgs(out));
  ASSERT_EQ(first.Wait(), 0) << "one output must fit in the 14 MB disk:\n" << first.output();
  const auto before = testing::FolderSnapshot(out);
  LvbaProcess second(RunArgs(out));
  const int status = second.Wait();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << second.output();
  EXPECT_NE(second.output().find("lvba: error: "), std::string::npos) << second.output();
  EXPECT_NE(second.output().find(out + ".tmp-"), std::string::npos) << "the error names no file:\n" << second.output();
  EXPECT_EQ(second.output().find("internal error"), std::string::npos) << second.output();
  EXPECT_TRUE(testing::FolderSnapshot(out) == before) << "the earlier output changed";
  for (const std::string& left : testing::TemporariesBelow(disk)) ADD_FAILURE() << "left behind: " << left;
}

}  // namespace
}  // namespace lvba
