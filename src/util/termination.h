#pragma once
// What a termination signal (SIGTERM, SIGINT, SIGHUP) leaves behind. Its default action ends the
// process where it stands: outputs being built stay as `OUT.tmp-PID-N` until a later run clears
// them. With InstallTerminationCleanup() a signal instead removes every registered temporary (an
// output folder or file being built, a lock file), then ends the process with the same signal, so
// the caller still sees it killed. The handler only writes a byte to a pipe; a watcher thread does
// the removing, after parking every other thread (a real-time signal whose handler never returns)
// so that no writer recreates what it removed. A commit (the renames that publish an output) holds the registry, so a signal that
// arrives meanwhile waits for it and the output is either published whole or not at all.

#include <mutex>
#include <string>

namespace lvba {

// Installs the handlers and the watcher thread; later calls do nothing.
void InstallTerminationCleanup();

// Paths removed (recursively) when a termination signal arrives.
void RegisterTemporary(const std::string& path);
void UnregisterTemporary(const std::string& path);

// While held, no cleanup starts; a signal's cleanup waits for it. Reentrant.
std::unique_lock<std::recursive_mutex> HoldTemporaries();

}  // namespace lvba
