// The subcommands of `attslam`, one pair per cmd_<name>.cc: what its help says and its entry point, which parses
// `argv` (the words after the subcommand's name) and returns the process exit code.
#pragma once

#include <string>
#include <vector>

#include "runtime/apps/cli.h"

namespace attslam::cli {

CommandText InfoCommandText();
int RunInfo(const std::vector<std::string>& argv);

CommandText EvalCommandText();
int RunEval(const std::vector<std::string>& argv);

CommandText SynthCommandText();
int RunSynth(const std::vector<std::string>& argv);

CommandText OrbCommandText();
int RunOrb(const std::vector<std::string>& argv);

CommandText BaCommandText();
int RunBa(const std::vector<std::string>& argv);

CommandText RunCommandText();
int RunRun(const std::vector<std::string>& argv);

CommandText ModelCommandText();
int RunModel(const std::vector<std::string>& argv);

CommandText SaliencyCommandText();
int RunSaliency(const std::vector<std::string>& argv);

CommandText CompareCommandText();
int RunCompare(const std::vector<std::string>& argv);

CommandText ReportCommandText();
int RunReport(const std::vector<std::string>& argv);

}  // namespace attslam::cli
