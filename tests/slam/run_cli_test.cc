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

nlohmann::json ReadJson(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return nlohmann::json::parse(s.str());
}

// --realtime: every frame is either tracked or dropped; with a queue deeper than the run nothing is dropped, and
// frames.csv gives each frame's queue wait and latency (a latency covers the wait). Bad flags exit 2 naming them.
TEST(RunCli, RealtimeReplayTracksOrDropsEveryFrameAndReportsLatency) {
  const fs::path dir = TempDir("realtime");
  const std::string sequence = (dir / "first" / "sequence").string();
  CliRun r = Attslam("--out " + (dir / "first").string() + " --max-frames 60 --realtime --rate 10");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("realtime replay at 10x, drop:"), std::string::npos) << r.out;
  nlohmann::json stats = ReadJson(dir / "first" / "stats.json");
  EXPECT_EQ(stats["frames"].get<int>() + stats["realtime"]["frames_dropped"].get<int>(), 60);
  EXPECT_EQ(stats["realtime"]["policy"], "drop");
  EXPECT_EQ(stats["realtime"]["rate"].get<double>(), 10.0);

  r = Attslam(sequence + " --max-frames 60 --out " + (dir / "queue").string() +
              " --realtime --rate 10 --realtime-policy queue:1000");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  stats = ReadJson(dir / "queue" / "stats.json");
  EXPECT_EQ(stats["frames"].get<int>(), 60);
  EXPECT_EQ(stats["realtime"]["frames_dropped"].get<int>(), 0);
  EXPECT_EQ(stats["realtime"]["policy"], "queue:1000");
  EXPECT_GE(stats["realtime"]["latency_ms"]["median"].get<double>(), 0.0);
  std::ifstream csv(dir / "queue" / "frames.csv");
  std::string header, line;
  std::getline(csv, header);
  ASSERT_NE(header.find(",dropped_before,queue_wait_ms,latency_ms"), std::string::npos) << header;
  int rows = 0;
  while (std::getline(csv, line)) {
    const std::size_t c3 = line.rfind(','), c2 = line.rfind(',', c3 - 1), c1 = line.rfind(',', c2 - 1);
    EXPECT_EQ(line.substr(c1 + 1, c2 - c1 - 1), "0") << line;
    const double wait = std::stod(line.substr(c2 + 1, c3 - c2 - 1)), latency = std::stod(line.substr(c3 + 1));
    EXPECT_GE(wait, 0.0) << line;
    EXPECT_GE(latency, wait) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 60);

  const std::string out = " --out " + (dir / "bad").string();
  r = Attslam(sequence + out + " --realtime --rate 0");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--rate: must be > 0, got 0"), std::string::npos) << r.out;
  r = Attslam(sequence + out + " --rate 2");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--rate and --realtime-policy need --realtime"), std::string::npos) << r.out;
  r = Attslam(sequence + out + " --realtime --realtime-policy queue:0");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--realtime-policy: expected drop or queue:N with N >= 1, got 'queue:0'"), std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(dir / "bad")) << "nothing runs on a bad command line";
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
