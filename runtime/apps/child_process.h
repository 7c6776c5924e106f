// Running one program as a child process and waiting for it: what `attslam compare` does for every run, so that a
// crash or an error in one run ends that run only, and the comparison records it and goes on.
//
// posix_spawn, not system(): no shell parses the arguments (a sequence path with spaces or quotes stays one
// argument), and the exit code and a killing signal come back separately. The child starts with an empty signal
// mask and the default action for SIGINT and SIGTERM whatever the parent blocked, so a child that handles Ctrl-C
// itself (attslam run: stop after this frame, write the outputs) does so while its parent has them blocked.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "kernels/common/status.h"

namespace attslam::cli {

struct ChildCommand {
  std::filesystem::path executable;   // run as is, not looked up on PATH
  std::vector<std::string> args;      // argv[1..]; argv[0] is `executable`
  std::filesystem::path stdout_file;  // created or truncated; the child's stdout
  std::filesystem::path stderr_file;  // created or truncated; the child's stderr
};

struct ChildExit {
  int exit_code = 0;  // the child's exit status, or 128 + signal when a signal ended it (the shell's convention)
  int signal = 0;     // the signal that ended it, 0 when it exited
  double wall_s = 0;  // from spawn to exit
  bool ok() const { return exit_code == 0 && signal == 0; }
};

// Spawns the command and waits for it. An error only when it could not be started (the executable or an output
// file); whatever the child then does is in ChildExit.
Result<ChildExit> RunChild(const ChildCommand& command);

// The last `max_lines` lines of a text file, at most its last `max_bytes` bytes; "" when it cannot be read.
std::string FileTail(const std::filesystem::path& path, std::size_t max_lines = 5, std::size_t max_bytes = 2000);

}  // namespace attslam::cli
