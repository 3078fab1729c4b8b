#pragma once
// The lvba command line: one CLI11 app with a subcommand per stage. Exceptions become one line on
// stderr and a non-zero exit code (1: bad input or failed stage, 2: bad command line; 3: `run`/`demo`
// completed but some stage had nothing to optimise, see kExitDegraded).

namespace lvba {

int RunCommandLine(int argc, char** argv);

}  // namespace lvba
