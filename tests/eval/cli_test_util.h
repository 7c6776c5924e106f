// Running `attslam eval` in-process (the attslam_cli library) and through the built binary.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"

namespace attslam::eval::testing {

struct CliRun {
  int code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs the command as main.cc does after the word "eval", with stdout/stderr captured (a command-line error is
// printed to stderr and returns kExitUsage).
inline CliRun RunEvalInProcess(const std::vector<std::string>& argv) {
  CliRun r;
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  r.code = cli::RunEval(argv);
  std::fflush(stdout);
  std::fflush(stderr);
  r.out = ::testing::internal::GetCapturedStdout();
  r.err = ::testing::internal::GetCapturedStderr();
  return r;
}

// `binary args...` through the shell (arguments must not need quoting), stdout captured, stderr to /dev/null.
inline CliRun RunBinary(const std::string& binary, const std::vector<std::string>& argv) {
  std::string cmd = binary;
  for (const std::string& a : argv) cmd += " " + a;
  cmd += " 2>/dev/null";
  CliRun r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace attslam::eval::testing
