#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "runtime/apps/cli.h"

namespace attslam::cli {
namespace {

namespace fs = std::filesystem;

// A command declared as the subcommands declare theirs: a positional, a number with a default, an integer and a
// flag, bound to a plain struct.
struct Demo {
  std::string file;
  double max_dt = 0.01;
  long long count = 3;
  bool json = false;
};

CommandText DemoText() {
  return {"demo", "a test command", "attslam demo FILE [--max-dt S] [--count N] [--json]", "What demo does."};
}

struct Parsed {
  std::optional<int> exit_code;  // nullopt: parsed, the command would run
  Demo demo;
  std::string out, err;
};

Parsed ParseDemo(const std::vector<std::string>& argv) {
  Parsed p;
  CLI::App app;
  SetUpCommand(app, DemoText());
  app.add_option("FILE", p.demo.file, "the input")->type_name("")->required();
  app.add_option("--max-dt", p.demo.max_dt, "max time difference")
      ->type_name("S")
      ->check(ExpectNumber())
      ->capture_default_str();
  app.add_option("--count", p.demo.count, "how many")->type_name("N")->check(ExpectInteger());
  app.add_flag("--json", p.demo.json, "print JSON");
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  p.exit_code = ParseCommandLine(app, DemoText(), argv);
  std::fflush(stdout);
  std::fflush(stderr);
  p.out = ::testing::internal::GetCapturedStdout();
  p.err = ::testing::internal::GetCapturedStderr();
  return p;
}

TEST(CommandLine, ParsesValuesFlagsAndPositionals) {
  const Parsed a = ParseDemo({"file.txt", "--max-dt", "0.02", "--json", "--count", "-12"});
  ASSERT_FALSE(a.exit_code) << a.err;
  EXPECT_EQ(a.demo.file, "file.txt");
  EXPECT_TRUE(a.demo.json);
  EXPECT_EQ(a.demo.max_dt, 0.02);
  EXPECT_EQ(a.demo.count, -12);
  const Parsed b = ParseDemo({"--max-dt=0.5", "f"});
  ASSERT_FALSE(b.exit_code) << b.err;
  EXPECT_EQ(b.demo.max_dt, 0.5);
  const Parsed c = ParseDemo({"f"});
  ASSERT_FALSE(c.exit_code) << c.err;
  EXPECT_EQ(c.demo.max_dt, 0.01) << "the declared default";
  EXPECT_EQ(c.demo.count, 3);
  EXPECT_FALSE(c.demo.json);
  const Parsed repeated = ParseDemo({"f", "--max-dt", "1", "--max-dt", "2"});
  ASSERT_FALSE(repeated.exit_code) << repeated.err;
  EXPECT_EQ(repeated.demo.max_dt, 2.0) << "a repeated option keeps its last value";
  EXPECT_EQ(ParseDemo({"f", "--count", "+7"}).demo.count, 7);
  EXPECT_EQ(ParseDemo({"f", "--count", "0"}).demo.count, 0);
  EXPECT_TRUE(a.out.empty() && a.err.empty());
}

TEST(CommandLine, RejectsWhatItDoesNotKnowNamingIt) {
  // Each bad command line: exit code 2, one message on stderr that starts with the command and names the culprit.
  const std::pair<std::vector<std::string>, std::string> cases[] = {
      {{"f", "--frobnicate"}, "--frobnicate"},
      {{"f", "-x"}, "-x"},
      {{"f", "--max-dt"}, "--max-dt"},  // no value
      {{"f", "g"}, "not expected: g"},
      {{}, "FILE is required"},
      {{"f", "--max-dt", "fast"}, "--max-dt: expected a number, got 'fast'"},
      {{"f", "--max-dt="}, "--max-dt"},
      {{"f", "--count", "1.5"}, "--count: expected an integer, got '1.5'"},
      // CLI11 alone would read these with base detection: 010 as 8, 0x10 as 16.
      {{"f", "--count", "010"}, "--count: expected an integer, got '010'"},
      {{"f", "--count", "0x10"}, "--count: expected an integer, got '0x10'"},
      {{"f", "--count", "99999999999999999999"}, "--count: expected an integer"},  // CLI11 would clamp it
      {{"f", "--count", "+-5"}, "--count: expected an integer, got '+-5'"},
      {{"f", "--count", ""}, "--count: expected an integer, got ''"},
  };
  for (const auto& [argv, culprit] : cases) {
    const Parsed p = ParseDemo(argv);
    EXPECT_EQ(p.exit_code, kExitUsage) << culprit;
    EXPECT_EQ(p.err.rfind("attslam demo: invalid argument: ", 0), 0u) << p.err;
    EXPECT_NE(p.err.find(culprit), std::string::npos) << "expected '" << culprit << "' in: " << p.err;
    EXPECT_NE(p.err.find("(see attslam demo --help)"), std::string::npos) << p.err;
    EXPECT_TRUE(p.out.empty()) << p.out;
  }
  const Parsed help = ParseDemo({"--help"});
  EXPECT_EQ(help.exit_code, kExitOk) << "--help needs no positionals";
  EXPECT_NE(help.out.find("usage: attslam demo"), std::string::npos) << help.out;
  EXPECT_TRUE(help.err.empty()) << help.err;
  EXPECT_EQ(ParseDemo({"f", "-h"}).exit_code, kExitOk);
}

TEST(CommandLine, HelpListsEveryOption) {
  const std::string help = ParseDemo({"--help"}).out;
  EXPECT_EQ(help.rfind(
                "usage: attslam demo FILE [--max-dt S] [--count N] [--json]\n\na test command\n\nWhat demo does.\n", 0),
            0u)
      << help;
  EXPECT_NE(help.find("FILE"), std::string::npos);
  EXPECT_NE(help.find("the input"), std::string::npos);
  EXPECT_NE(help.find("--max-dt S"), std::string::npos) << help;
  EXPECT_NE(help.find("max time difference (default 0.01)"), std::string::npos) << help;
  EXPECT_NE(help.find("--count N"), std::string::npos) << help;
  EXPECT_NE(help.find("how many\n"), std::string::npos) << "no default shown when none is declared: " << help;
  EXPECT_NE(help.find("--json"), std::string::npos);
  EXPECT_NE(help.find("print JSON"), std::string::npos);
  EXPECT_NE(help.find("-h,--help"), std::string::npos);
  EXPECT_NE(help.find("print this help"), std::string::npos);
}

struct CliRun {
  int exit_code = -1;
  std::string out;  // stdout and stderr
};

// Runs the binary through the shell with `env` assignments (e.g. "ATTSLAM_ISA=scalar") before it.
CliRun RunAttslam(const std::string& args, const std::string& env = "") {
  CliRun r;
  const std::string cmd = env + " " + std::string(ATTSLAM_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) r.out += buf.data();
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("attslam_cli_test_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

TEST(AttslamBinary, HelpVersionAndUnknownCommands) {
  CliRun help = RunAttslam("--help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* cmd : {"info", "eval", "synth", "orb", "ba"}) EXPECT_NE(help.out.find(cmd), std::string::npos) << cmd;
  EXPECT_EQ(RunAttslam("--version").exit_code, 0);
  CliRun unknown = RunAttslam("frobnicate");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.out.find("unknown command 'frobnicate'"), std::string::npos);
  EXPECT_EQ(RunAttslam("").exit_code, 2);
  for (const char* cmd : {"info", "eval", "synth", "orb", "ba"}) {
    CliRun h = RunAttslam(std::string(cmd) + " --help");
    EXPECT_EQ(h.exit_code, 0) << cmd;
    EXPECT_NE(h.out.find("usage: attslam " + std::string(cmd)), std::string::npos) << h.out;
  }
}

// Every subcommand's --help lists each of its options with its description (the flags of the hand-written parser
// CLI11 replaced, so none was lost).
TEST(AttslamBinary, HelpOfEachCommandListsItsOptions) {
  const std::pair<std::string, std::vector<std::string>> commands[] = {
      {"info", {"--json"}},
      {"eval",
       {"--gt FILE", "--est FILE", "--format F", "--align A", "--pairing P", "--max-dt,--max-diff S", "--offset S",
        "--gt-to-camera YAML", "--delta N", "--delta-unit U", "--json",
        "largest |t_est + offset - t_gt| paired by time, seconds (default 0.01)"}},
      {"synth",
       {"--trajectory TUM", "--sensor YAML", "--out DIR", "--textures DIR", "--seed N", "--noise SIGMA",
        "--blur EXPOSURE_MS", "--start S", "--duration S", "--overwrite", "--json",
        "Gaussian sensor noise, grey levels (default 2)"}},
      {"orb",
       {"IMAGE_DIR", "--features N", "--levels L", "--scale S", "--isa NAME", "--repeat R", "--two-threads",
        "--compare-opencv", "--json", "scale factor between levels (default 1.2)"}},
      {"ba",
       {"PROBLEM", "--threads N", "--max-iterations K", "--huber DELTA", "--linear TYPE", "--output FILE", "--log",
        "--json", "maximum LM iterations (trial steps) (default 50)"}},
      {"run",
       {"SEQUENCE_DIR", "--config YAML", "--out DIR", "--threads N", "--pin", "--max-frames N", "--seed N", "--json",
        "--entropy MODE", "--entropy-threshold X", "--skip-bad-frames", "--loop N", "--trace FILE.json",
        "--trace-capacity N", "[THREAD=CORE,...]", "1: synchronous, 2: tracking and mapping threads (default 2)"}},
      {"model",
       {"SUBCOMMAND", "MODEL", "--calib IMAGE_DIR", "--out FILE", "--max-frames N", "--data DIR", "--split CSV",
        "--which SPLIT", "--isa ISA", "--no-baselines", "--frames DIR", "--json",
        "eval: which rows to score: val, tune or train (default val)"}},
  };
  for (const auto& [cmd, options] : commands) {
    const CliRun h = RunAttslam(cmd + " --help");
    EXPECT_EQ(h.exit_code, 0) << cmd;
    EXPECT_EQ(h.out.rfind("usage: attslam " + cmd, 0), 0u) << h.out;
    for (const std::string& o : options)
      EXPECT_NE(h.out.find(o), std::string::npos) << cmd << ": " << o << "\n" << h.out;
    EXPECT_NE(h.out.find("print this help"), std::string::npos) << h.out;
  }
}

// A malformed value and an unknown option are command-line errors of every subcommand: exit code 2, and the message
// names the option. Nothing runs: each case fails in the parser.
TEST(AttslamBinary, BadValuesAndUnknownOptionsExitWith2NamingTheOption) {
  const std::pair<std::string, std::string> cases[] = {
      {"run --threads two", "attslam run: invalid argument: --threads: expected an integer, got 'two'"},
      {"run --max-frames 1e3", "--max-frames: expected an integer, got '1e3'"},
      {"run --frobnicate", "--frobnicate"},
      {"run --seed", "--seed"},
      {"run a b", "not expected: b"},
      {"run --entropy-threshold 0.9x", "--entropy-threshold: expected a number, got '0.9x'"},
      {"eval --gt g.txt --est e.txt --max-dt fast", "attslam eval: invalid argument: --max-dt: expected a number"},
      {"eval --gt g.txt --est e.txt --delta 1x", "--delta: expected a number, got '1x'"},
      {"eval --gt g.txt --est e.txt --bogus", "--bogus"},
      {"synth --seed 1.5", "--seed: expected an integer, got '1.5'"},
      {"synth --out", "--out"},
      {"orb frames --repeat many", "--repeat: expected an integer, got 'many'"},
      {"orb", "IMAGE_DIR is required"},
      {"ba problem.txt --huber soft", "--huber: expected a number, got 'soft'"},
      {"ba problem.txt --threads=", "--threads"},
      {"model info m.safetensors --max-frames lots", "--max-frames: expected an integer, got 'lots'"},
      {"model info", "MODEL"},
      {"info --verbose", "--verbose"},
  };
  for (const auto& [args, message] : cases) {
    const CliRun r = RunAttslam(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << args << ": expected '" << message << "' in\n" << r.out;
  }
}

TEST(AttslamBinary, InfoReportsTheIsaAndHonoursTheOverride) {
  CliRun info = RunAttslam("info --json");
  EXPECT_EQ(info.exit_code, 0) << info.out;
  EXPECT_NE(info.out.find("\"isa\""), std::string::npos);
  CliRun forced = RunAttslam("info", "ATTSLAM_ISA=scalar");
  EXPECT_EQ(forced.exit_code, 0);
  EXPECT_NE(forced.out.find("scalar (forced by ATTSLAM_ISA)"), std::string::npos) << forced.out;
  CliRun bad = RunAttslam("info", "ATTSLAM_ISA=sse9");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.out.find("ATTSLAM_ISA"), std::string::npos);
}

TEST(AttslamBinary, SynthWritesASequenceAndRefusesBadInput) {
  const fs::path dir = TempDir("synth");
  CliRun ok = RunAttslam("synth --duration 0.3 --out " + (dir / "seq").string());
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_TRUE(fs::exists(dir / "seq/mav0/cam0/data.csv"));
  EXPECT_TRUE(fs::exists(dir / "seq/groundtruth_cam0.txt"));

  {
    std::ofstream f(dir / "short.txt");
    f << "# one pose only\n1.0 0 0 0 0 0 0 1\n";
  }
  CliRun short_traj = RunAttslam("synth --trajectory " + (dir / "short.txt").string() + " --out " + (dir / "x").string());
  EXPECT_EQ(short_traj.exit_code, 1) << short_traj.out;
  EXPECT_NE(short_traj.out.find("short.txt"), std::string::npos) << short_traj.out;
  EXPECT_FALSE(fs::exists(dir / "x"));

  CliRun bad_flag = RunAttslam("synth --noise loud");
  EXPECT_EQ(bad_flag.exit_code, 2);
  EXPECT_NE(bad_flag.out.find("--noise"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace attslam::cli
