// The `attslam` command line: one binary, subcommands, `--help` on each, human output by default and `--json`
// for scripts, and a TTY-aware progress bar on stderr.
//
// A subcommand is a function `int Run(const ArgList&)` registered in main.cc with its name, one-line summary
// and usage text. It returns the process exit code: 0 on success, kExitUsage for a bad command line,
// kExitFailure for bad input or a failed job. Errors are printed by PrintError() as "attslam NAME: message".
#pragma once

#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kernels/common/status.h"

namespace attslam::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // bad input, a failed job
inline constexpr int kExitUsage = 2;    // a bad command line

// The declared options of a subcommand: what --help prints and what the parser accepts.
struct OptionSpec {
  std::string name;         // without dashes: "max-dt"
  std::string value_name;   // "S"; empty for a flag without value (--json)
  std::string help;         // one line
  std::string default_value;  // shown in --help; empty when there is none
};

struct CommandSpec {
  std::string name;                      // "eval"
  std::string summary;                   // one line, for `attslam --help`
  std::string usage;                     // "attslam eval --gt FILE --est FILE [options]"
  std::string description;               // a paragraph for `attslam eval --help`
  std::vector<OptionSpec> options;       // --help is added automatically
  int min_positionals = 0;
  int max_positionals = 0;
};

// Parsed arguments of one subcommand: --name value, --name=value, --flag, and positionals.
class ArgList {
 public:
  // Rejects unknown options, missing values and the wrong number of positionals, naming the option.
  static Result<ArgList> Parse(const CommandSpec& spec, const std::vector<std::string>& argv);

  bool help() const { return help_; }
  bool Has(std::string_view name) const;
  // The value given, else the spec's default, else nullopt.
  std::optional<std::string> Get(std::string_view name) const;
  std::string GetOr(std::string_view name, std::string_view fallback) const;
  // Typed accessors: a value that does not parse is an error naming the option ("--max-dt: expected a number").
  Result<double> GetDouble(std::string_view name, double fallback) const;
  Result<long long> GetInt(std::string_view name, long long fallback) const;
  const std::vector<std::string>& positionals() const { return positionals_; }

 private:
  const CommandSpec* spec_ = nullptr;
  std::map<std::string, std::string, std::less<>> values_;
  std::vector<std::string> positionals_;
  bool help_ = false;
};

std::string FormatHelp(const CommandSpec& spec);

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

 private:
  void Draw(long long done, bool final_draw);
  std::string label_;
  long long total_;
  bool tty_;
  bool finished_ = false;
  long long last_draw_ns_ = 0;
};

}  // namespace attslam::cli
