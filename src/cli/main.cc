#include "cli/commands.h"

int main(int argc, char** argv) { return lvba::RunCommandLine(argc, argv); }
