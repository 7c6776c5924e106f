// attslam: the command line. One binary, one subcommand per job; see `attslam --help`.
#include <cstdio>
#include <string>
#include <vector>

#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"

namespace attslam::cli {
namespace {

struct Command {
  CommandSpec (*spec)();
  int (*run)(const ArgList&);
};

std::vector<Command> AllCommands() {
  return {
      {&InfoCommandSpec, &RunInfo},
      {&EvalCommandSpec, &RunEval},
      {&SynthCommandSpec, &RunSynth},
      {&OrbCommandSpec, &RunOrb},
      {&BaCommandSpec, &RunBa},
      {&RunCommandSpec, &RunRun},
      {&ModelCommandSpec, &RunModel},
  };
}

void PrintTopLevelHelp() {
  std::printf(
      "attslam %s: embedded runtime for Attention-SLAM (saliency-weighted monocular ORB-SLAM)\n\n"
      "usage: attslam COMMAND [options]   (attslam COMMAND --help for its options)\n\ncommands:\n",
      ATTSLAM_VERSION);
  for (const Command& c : AllCommands()) {
    const CommandSpec s = c.spec();
    std::printf("  %-10s %s\n", s.name.c_str(), s.summary.c_str());
  }
}

int Main(int argc, char** argv) {
  if (argc < 2) {
    PrintTopLevelHelp();
    return kExitUsage;
  }
  const std::string name = argv[1];
  if (name == "-h" || name == "--help" || name == "help") {
    PrintTopLevelHelp();
    return kExitOk;
  }
  if (name == "--version") {
    std::printf("attslam %s\n", ATTSLAM_VERSION);
    return kExitOk;
  }
  for (const Command& c : AllCommands()) {
    const CommandSpec spec = c.spec();
    if (spec.name != name) continue;
    Result<ArgList> args = ArgList::Parse(spec, std::vector<std::string>(argv + 2, argv + argc));
    if (!args.ok()) {
      PrintError(name, args.status());
      return kExitUsage;
    }
    if (args->help()) {
      std::fputs(FormatHelp(spec).c_str(), stdout);
      return kExitOk;
    }
    return c.run(*args);
  }
  std::fprintf(stderr, "attslam: unknown command '%s' (see attslam --help)\n", name.c_str());
  return kExitUsage;
}

}  // namespace
}  // namespace attslam::cli

int main(int argc, char** argv) { return attslam::cli::Main(argc, argv); }
