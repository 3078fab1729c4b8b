#pragma once
// The fixture of the suites that judge one whole `lvba run` on a simulated recording: the
// simulation and the run happen once per suite, every test reads the same output folder.
//   struct MyArgs { static constexpr const char* kSimulate = "--frames 10"; static constexpr const char* kRun = "--quiet"; };
//   using MySuite = testing::SimulatedRunTest<MyArgs>;   // DIR/sim, DIR/out; run_->exit_code, run_->output

#include <gtest/gtest.h>

#include <string>

#include "support/run_command.h"
#include "support/temp_dir.h"

namespace lvba::testing {

template <typename Args>
class SimulatedRunTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    run_ = new CommandResult(SimulateAndRun(LVBA_BINARY, dir_->path(), Args::kSimulate, Args::kRun));
  }
  static void TearDownTestSuite() {
    delete run_;
    delete dir_;
  }
  static inline TempDir* dir_ = nullptr;
  static inline CommandResult* run_ = nullptr;
};

}  // namespace lvba::testing
