// The subcommands of `attslam`, one pair per cmd_<name>.cc: its spec (name, usage, options) and its entry point.
#pragma once

#include "runtime/apps/cli.h"

namespace attslam::cli {

CommandSpec InfoCommandSpec();
int RunInfo(const ArgList& args);

CommandSpec EvalCommandSpec();
int RunEval(const ArgList& args);

CommandSpec SynthCommandSpec();
int RunSynth(const ArgList& args);

CommandSpec OrbCommandSpec();
int RunOrb(const ArgList& args);

CommandSpec BaCommandSpec();
int RunBa(const ArgList& args);

CommandSpec RunCommandSpec();
int RunRun(const ArgList& args);

CommandSpec ModelCommandSpec();
int RunModel(const ArgList& args);

}  // namespace attslam::cli
