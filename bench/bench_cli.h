// Command-line parsing of the bench programs that take their own options (slam_sequences, bal_vs_ceres,
// synth_realism): CLI11, as the `attslam` command line, with its exit codes: 0 after --help, 2 for a bad command
// line. The Google Benchmark programs (*_benchmark.cc) have no options of their own; benchmark::Initialize parses
// their --benchmark_* flags.
#pragma once

#include <optional>

#include <CLI/CLI.hpp>

namespace attslam::bench {

// Parses argv into the options declared on `app`. nullopt: go on. Otherwise the exit code to return at once, after
// CLI11 printed the help (stdout, exit 0) or what is wrong with the command line (stderr, exit 2).
inline std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints; its return value is CLI11's own code per error kind (106, 109, ...)
    return e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success) ? 0 : 2;
  }
  return std::nullopt;
}

}  // namespace attslam::bench
