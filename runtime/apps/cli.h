// The `attslam` command line: one binary, subcommands, `--help` on each, human output by default and `--json`
// for scripts, and a TTY-aware progress bar on stderr.
//
// Options are parsed by CLI11 (Debian's libcli11-dev). A subcommand is a function
// `int RunName(const std::vector<std::string>& argv)` (argv: the words after its name), listed in main.cc with its
// CommandText. It binds its options to a plain struct on a CLI::App set up by SetUpCommand, calls
// ParseCommandLine, then checks the values and runs. It returns the process exit code: 0 on success, kExitUsage for
// a bad command line (unknown option, missing or malformed value, value out of range; the message names the
// option), kExitFailure for bad input or a failed job. Errors are printed by PrintError() as "attslam NAME: message".
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "kernels/common/status.h"

namespace attslam::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // bad input, a failed job
inline constexpr int kExitUsage = 2;    // a bad command line

// What `attslam --help` and `attslam NAME --help` say about a subcommand.
struct CommandText {
  std::string name;         // "eval"
  std::string summary;      // one line, for `attslam --help`
  std::string usage;        // "attslam eval --gt FILE --est FILE [options]"
  std::string description;  // a paragraph for `attslam eval --help`
};

// Prepares `app` for the options of one subcommand: -h/--help ("print this help"), the help layout (usage, summary,
// description, then every option with its value name, description and "(default X)" when it has one), and the
// rules of the command line: a repeated option keeps its last value, and words that are neither a declared option
// nor a declared positional are an error.
void SetUpCommand(CLI::App& app, const CommandText& text);

// Parses `argv` into the options declared on `app`. nullopt: parsed, run the command. Otherwise the exit code to
// return at once: kExitOk when --help printed the help to stdout, kExitUsage after printing what is wrong as
// "attslam NAME: invalid argument: --max-dt: expected a number, got 'fast'".
std::optional<int> ParseCommandLine(CLI::App& app, const CommandText& text, const std::vector<std::string>& argv);

// Checks for numeric option values, so a malformed value is reported as "--NAME: expected ..., got 'x'" (CLI11
// prefixes the option's name) before CLI11 converts it. ExpectInteger accepts decimal integers only: CLI11 reads
// integers with C base detection (base 0), so "010" would silently be 8 and "0x10" 16.
CLI::Validator ExpectNumber();
CLI::Validator ExpectInteger();

// "attslam eval: parse error: gt.txt:3: expected 8 columns, found 7"
void PrintError(std::string_view command, const Status& status);

// A progress bar on stderr that draws itself only when stderr is a terminal (and at most ~10 times a second);
// elsewhere it prints nothing until Finish(), so logs and CI output stay clean.
class ProgressBar {
 public:
  ProgressBar(std::string label, long long total);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void Update(long long done);
  void Finish();
  // Clears the bar's line so that a message can be printed on stderr; the next Update draws the bar again.
  void Interrupt();

 private:
  void Draw(long long done, bool final_draw);
  std::string label_;
  long long total_;
  bool tty_;
  bool finished_ = false;
  long long last_draw_ns_ = 0;
};

}  // namespace attslam::cli
