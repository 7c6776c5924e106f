// `attslam run` as a user meets it: exit codes, messages, and Ctrl-C writing everything computed so far.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("attslam_run_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

struct CliRun {
  int exit_code = -1;
  std::string out;
};

CliRun Attslam(const std::string& args) {
  CliRun r;
  FILE* p = popen((std::string(ATTSLAM_BINARY) + " run " + args + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) r.out += buf.data();
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(RunCli, BadInputIsAClearErrorWithExitCodeOne) {
  const fs::path dir = TempDir("bad");
  const CliRun missing = Attslam((dir / "nowhere").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(missing.exit_code, 1) << missing.out;
  EXPECT_NE(missing.out.find("attslam run:"), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("nowhere"), std::string::npos) << missing.out;

  const CliRun threads = Attslam((dir / "nowhere").string() + " --threads 3");
  EXPECT_EQ(threads.exit_code, 2) << threads.out;
  EXPECT_NE(threads.out.find("--threads"), std::string::npos) << threads.out;
  fs::remove_all(dir);
}

TEST(RunCli, BadSaliencyOptionsNameTheFlagOrTheFile) {
  const fs::path dir = TempDir("saliency");
  const std::string out = " --out " + (dir / "out").string() + " --max-frames 5";
  CliRun r = Attslam("--saliency gaze" + out);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--saliency"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("expected none, salnavnet"), std::string::npos) << r.out;
  r = Attslam("--saliency centre --saliency-floor 300" + out);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--saliency-floor"), std::string::npos) << r.out;
  r = Attslam("--saliency salnavnet --model-dir " + (dir / "models").string() + out);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find((dir / "models" / "salnavnet_lite_int8.safetensors").string()), std::string::npos) << r.out;
  r = Attslam("--saliency maps:" + (dir / "no_maps").string() + out);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("no_maps"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

// Bad entropy flags are command-line errors (exit 2) naming the flag, found before anything is rendered or run.
TEST(RunCli, BadEntropyOptionsNameTheFlag) {
  const fs::path dir = TempDir("entropy");
  const std::string out = " --out " + (dir / "out").string() + " --max-frames 5";
  CliRun r = Attslam("--entropy sometimes" + out);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("attslam run: invalid argument: --entropy: expected off, veto, trigger or both, got "
                       "'sometimes'"),
            std::string::npos)
      << r.out;
  r = Attslam("--entropy VETO" + out);  // names are exact
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--entropy: expected off"), std::string::npos) << r.out;
  r = Attslam("--entropy veto --entropy-threshold 0" + out);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--entropy-threshold: Entropy.threshold: expected a finite number > 0"), std::string::npos)
      << r.out;
  r = Attslam("--entropy-threshold -1" + out);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--entropy-threshold"), std::string::npos) << r.out;
  r = Attslam("--entropy-threshold high" + out);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--entropy-threshold: expected a number, got 'high'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out")) << "nothing runs on a bad command line";
  fs::remove_all(dir);
}

TEST(RunCli, CtrlCStopsAndStillWritesEverything) {
  const fs::path dir = TempDir("sigint");
  // The built-in sequence, rendered by the command itself, then tracked; SIGINT arrives while tracking.
  const fs::path out = dir / "out";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string out_arg = out.string();
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(ATTSLAM_BINARY, ATTSLAM_BINARY, "run", "--out", out_arg.c_str(), "--threads", "2", "--max-frames", "400",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until tracking has started (the rendered sequence is complete), then a little more.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  while (!fs::exists(out / "sequence" / "mav0" / "cam0" / "data.csv") && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  const int code = WEXITSTATUS(status);
  // 130 when the signal arrived while tracking; 0 if the machine was fast enough to finish first.
  EXPECT_TRUE(code == 130 || code == 0) << code;
  for (const char* f : {"trajectory.txt", "keyframes.txt", "frames.csv", "stats.json"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  std::ifstream in(out / "stats.json");
  std::stringstream s;
  s << in.rdbuf();
  const nlohmann::json stats = nlohmann::json::parse(s.str());
  EXPECT_EQ(stats["stopped_early"].get<bool>(), code == 130);
  EXPECT_GT(stats["frames"].get<int>(), 0);
  fs::remove_all(dir);
}

}  // namespace
