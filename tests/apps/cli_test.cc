#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "runtime/apps/cli.h"

namespace attslam::cli {
namespace {

namespace fs = std::filesystem;

CommandSpec TestSpec() {
  CommandSpec s;
  s.name = "demo";
  s.usage = "attslam demo FILE [--max-dt S] [--json]";
  s.summary = "a test command";
  s.options = {{"max-dt", "S", "max time difference", "0.01"}, {"json", "", "print JSON", ""}};
  s.min_positionals = 1;
  s.max_positionals = 1;
  return s;
}

TEST(ArgList, ParsesValuesFlagsAndPositionals) {
  const CommandSpec spec = TestSpec();
  Result<ArgList> a = ArgList::Parse(spec, {"file.txt", "--max-dt", "0.02", "--json"});
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->positionals(), std::vector<std::string>{"file.txt"});
  EXPECT_TRUE(a->Has("json"));
  EXPECT_DOUBLE_EQ(a->GetDouble("max-dt", 0).value(), 0.02);
  Result<ArgList> b = ArgList::Parse(spec, {"--max-dt=0.5", "f"});
  ASSERT_TRUE(b.ok());
  EXPECT_DOUBLE_EQ(b->GetDouble("max-dt", 0).value(), 0.5);
  Result<ArgList> c = ArgList::Parse(spec, {"f"});
  ASSERT_TRUE(c.ok());
  EXPECT_DOUBLE_EQ(c->GetDouble("max-dt", 0).value(), 0.01) << "the spec's default";
  EXPECT_FALSE(c->Has("json"));
}

TEST(ArgList, RejectsWhatItDoesNotKnowNamingIt) {
  const CommandSpec spec = TestSpec();
  Result<ArgList> unknown = ArgList::Parse(spec, {"f", "--frobnicate"});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("--frobnicate"), std::string::npos);
  Result<ArgList> missing = ArgList::Parse(spec, {"f", "--max-dt"});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("needs a value"), std::string::npos);
  Result<ArgList> extra = ArgList::Parse(spec, {"f", "g"});
  ASSERT_FALSE(extra.ok());
  EXPECT_NE(extra.status().message().find("'g'"), std::string::npos);
  Result<ArgList> none = ArgList::Parse(spec, {});
  ASSERT_FALSE(none.ok());
  Result<ArgList> bad_number = ArgList::Parse(spec, {"f", "--max-dt", "fast"});
  ASSERT_TRUE(bad_number.ok());
  Result<double> d = bad_number->GetDouble("max-dt", 0);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find("--max-dt: expected a number, got 'fast'"), std::string::npos);
  EXPECT_TRUE(ArgList::Parse(spec, {"--help"})->help()) << "--help needs no positionals";
}

TEST(ArgList, HelpListsEveryOption) {
  const std::string help = FormatHelp(TestSpec());
  EXPECT_NE(help.find("usage: attslam demo"), std::string::npos);
  EXPECT_NE(help.find("--max-dt S"), std::string::npos);
  EXPECT_NE(help.find("(default 0.01)"), std::string::npos);
  EXPECT_NE(help.find("--help"), std::string::npos);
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
