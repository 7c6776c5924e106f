// attslam: the command line. One binary, one subcommand per job; see `attslam --help`.
#include <cstdio>
#include <string>
#include <vector>

#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"

namespace attslam::cli {
namespace {

struct Command {
  CommandText (*text)();
  int (*run)(const std::vector<std::string>&);
};

std::vector<Command> AllCommands() {
  // One command per line, in the order `attslam --help` lists them.
  // clang-format off
  return {
      {&InfoCommandText, &RunInfo},
      {&EvalCommandText, &RunEval},
      {&SynthCommandText, &RunSynth},
      {&OrbCommandText, &RunOrb},
      {&BaCommandText, &RunBa},
      {&RunCommandText, &RunRun},
      {&ModelCommandText, &RunModel},
      {&SaliencyCommandText, &RunSaliency},
      {&CompareCommandText, &RunCompare},
      {&ReportCommandText, &RunReport},
  };
  // clang-format on
}

void PrintTopLevelHelp() {
  std::printf(
      "attslam %s: embedded runtime for Attention-SLAM (saliency-weighted monocular ORB-SLAM)\n\n"
      "usage: attslam COMMAND [options]   (attslam COMMAND --help for its options)\n\ncommands:\n",
      ATTSLAM_VERSION);
  for (const Command& c : AllCommands()) {
    const CommandText s = c.text();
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
  // The subcommand is the first word; each parses the rest with its own CLI11 options (cli.h).
  for (const Command& c : AllCommands()) {
    if (c.text().name == name) return c.run(std::vector<std::string>(argv + 2, argv + argc));
  }
  std::fprintf(stderr, "attslam: unknown command '%s' (see attslam --help)\n", name.c_str());
  return kExitUsage;
}

}  // namespace
}  // namespace attslam::cli

int main(int argc, char** argv) { return attslam::cli::Main(argc, argv); }
