// `attslam run` as a user meets it: exit codes, messages, and Ctrl-C writing everything computed so far.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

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
  ASSERT_NE(header.find(",dropped_before,queue_wait_ms,latency_ms,"), std::string::npos) << header;
  auto fields_of = [](const std::string& text) {
    std::vector<std::string> fields;
    std::stringstream ss(text);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    if (!text.empty() && text.back() == ',') fields.push_back("");
    return fields;
  };
  const std::vector<std::string> names = fields_of(header);
  auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  const std::size_t dropped_at = column("dropped_before"), wait_at = column("queue_wait_ms"),
                    latency_at = column("latency_ms");
  ASSERT_LT(latency_at, names.size());
  int rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> fields = fields_of(line);
    ASSERT_EQ(fields.size(), names.size()) << line;
    EXPECT_EQ(fields[dropped_at], "0") << line;
    const double wait = std::stod(fields[wait_at]), latency = std::stod(fields[latency_at]);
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

// frames.csv as rows of column name -> text.
std::vector<std::map<std::string, std::string>> ReadFramesCsv(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::stringstream h(line); std::getline(h, line, ',');) names.push_back(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::map<std::string, std::string>& row = rows.emplace_back();
    std::stringstream cells(line);
    std::string cell;
    for (std::size_t i = 0; i < names.size() && std::getline(cells, cell, ','); ++i) row[names[i]] = cell;
  }
  return rows;
}

struct Slice {
  double begin_us = 0, end_us = 0;
};

// The trace of a run: (thread name, slice name, frame) -> the slices, checked to be Chrome trace events.
std::map<std::tuple<std::string, std::string, long long>, std::vector<Slice>> ReadTrace(
    const nlohmann::json& trace, std::set<std::string>* threads) {
  std::map<int, std::string> thread_names;
  for (const nlohmann::json& e : trace.at("traceEvents")) {
    if (e.at("ph") == "M" && e.at("name") == "thread_name") thread_names[e.at("tid")] = e.at("args").at("name");
  }
  for (const auto& [tid, name] : thread_names) threads->insert(name);
  std::map<std::tuple<std::string, std::string, long long>, std::vector<Slice>> slices;
  for (const nlohmann::json& e : trace.at("traceEvents")) {
    if (e.at("ph") != "X") continue;
    EXPECT_EQ(e.at("pid"), 1);
    EXPECT_TRUE(thread_names.count(e.at("tid")) == 1) << e.dump();
    EXPECT_GE(e.at("dur").get<double>(), 0.0) << e.dump();
    const long long frame = e.at("args").contains("frame") ? e.at("args").at("frame").get<long long>() : -1;
    const double ts = e.at("ts").get<double>();
    slices[{thread_names[e.at("tid")], e.at("name"), frame}].push_back({ts, ts + e.at("dur").get<double>()});
  }
  return slices;
}

// What `attslam report` reads beside stats.json: the run format, ate.csv holding exactly the pairs the ATE was
// computed from, and the saliency overlays of keyframes (JPEG files of frames that are keyframes).
void ExpectReportOutputs(const fs::path& out, const nlohmann::json& stats,
                         const std::vector<std::map<std::string, std::string>>& rows) {
  EXPECT_EQ(stats["format"], "attslam-run");
  EXPECT_EQ(stats["format_version"], 1);
  std::ifstream ate(out / "ate.csv");
  std::string line;
  std::getline(ate, line);
  EXPECT_EQ(line, "timestamp_ns,gt_x,gt_y,gt_z,est_x,est_y,est_z,error_m");
  double sum2 = 0;
  int pairs = 0;
  while (std::getline(ate, line)) {
    double v[8];
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                          &v[6], &v[7]),
              8)
        << line;
    EXPECT_NEAR(std::hypot(v[1] - v[4], v[2] - v[5], v[3] - v[6]), v[7], 2e-6) << line;
    sum2 += v[7] * v[7];
    ++pairs;
  }
  ASSERT_EQ(pairs, stats["ate"]["pairs"].get<int>());
  EXPECT_NEAR(std::sqrt(sum2 / pairs), stats["ate"]["rmse_m"].get<double>(), 1e-6);
  std::set<long long> keyframe_frames;
  for (const auto& row : rows) {
    if (row.at("keyframe") == "1") keyframe_frames.insert(std::stoll(row.at("index")));
  }
  const nlohmann::json& overlays = stats["saliency"]["keyframe_overlays"];
  ASSERT_GE(overlays.size(), 1u);
  EXPECT_LE(overlays.size(), 6u);
  long long previous = -1;
  for (const nlohmann::json& o : overlays) {
    const long long frame = o["frame"].get<long long>();
    EXPECT_GT(frame, previous);
    previous = frame;
    EXPECT_EQ(keyframe_frames.count(frame), 1u) << "overlay of frame " << frame << ", not a keyframe";
    std::ifstream jpeg(out / o["file"].get<std::string>(), std::ios::binary);
    unsigned char magic[2] = {0, 0};
    jpeg.read(reinterpret_cast<char*>(magic), 2);
    EXPECT_TRUE(magic[0] == 0xFF && magic[1] == 0xD8) << o["file"];
  }
}

// --trace: one track per thread; every frame has its frame and ORB slices on the tracking thread, every tracked
// frame its pose and local-map slices inside its frame slice, every keyframe its steps on the mapping thread
// (on the tracking thread with --threads 1), every saliency map a slice on the saliency thread; stats.json counts
// what was recorded. Bad --trace flags name themselves.
TEST(RunCli, TraceHasEveryStageOfEveryFrameOnItsThread) {
  const fs::path dir = TempDir("trace");
  const std::string sequence = (dir / "two" / "sequence").string();
  for (const int threads : {2, 1}) {
    const fs::path out = dir / (threads == 2 ? "two" : "one");
    const std::string source = threads == 2 ? "" : sequence + " ";
    // Two threads with the init worker, so that its track is checked too.
    const CliRun r = Attslam(source + "--out " + out.string() + " --max-frames 150 --saliency centre --threads " +
                             std::to_string(threads) + " --trace " + (out / "trace.json").string() +
                             (threads == 2 ? " --init-thread second-core" : ""));
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const nlohmann::json trace = ReadJson(out / "trace.json");
    const nlohmann::json stats = ReadJson(out / "stats.json");
    std::set<std::string> threads_seen;
    const auto slices = ReadTrace(trace, &threads_seen);
    const std::string mapping_thread = threads == 2 ? "mapping" : "tracking";
    const std::set<std::string> expected_threads =
        threads == 2 ? std::set<std::string>{"tracking", "mapping", "saliency", "initialisation"}
                     : std::set<std::string>{"tracking"};
    EXPECT_EQ(threads_seen, expected_threads);
    std::size_t tracking_events = 0;
    for (const nlohmann::json& e : trace["traceEvents"]) tracking_events += e["ph"] != "M" && e["tid"] == 1;
    EXPECT_EQ(stats["trace"]["threads"]["tracking"]["recorded"].get<std::size_t>(), tracking_events);
    EXPECT_EQ(stats["trace"]["threads"]["tracking"]["overwritten"].get<int>(), 0);

    const auto rows = ReadFramesCsv(out / "frames.csv");
    ASSERT_EQ(rows.size(), 150u);
    ExpectReportOutputs(out, stats, rows);
    int tracked = 0, keyframes = 0, initialising = 0;
    for (const auto& row : rows) {
      const long long f = std::stoll(row.at("index"));
      const auto one = [&](const std::string& thread, const std::string& name) -> const std::vector<Slice>* {
        const auto it = slices.find({thread, name, f});
        return it == slices.end() ? nullptr : &it->second;
      };
      const std::vector<Slice>* frame = one("tracking", "frame");
      ASSERT_TRUE(frame != nullptr && frame->size() == 1) << "frame " << f;
      ASSERT_TRUE(one("tracking", "orb") != nullptr) << "frame " << f;
      // Every stage of the frame on the tracking thread lies inside its frame slice (1 us of rounding).
      for (const auto& [key, list] : slices) {
        if (std::get<0>(key) != "tracking" || std::get<2>(key) != f) continue;
        for (const Slice& s : list) {
          EXPECT_GE(s.begin_us, frame->front().begin_us - 1) << std::get<1>(key) << " of frame " << f;
          EXPECT_LE(s.end_us, frame->front().end_us + 1) << std::get<1>(key) << " of frame " << f;
        }
      }
      if (row.at("state") == "not_initialized" || row.at("method") == "init") {
        initialising += one("tracking", "initialise") != nullptr;
      }
      if (threads == 2 && row.at("state") == "not_initialized") {
        // The init worker's attempts: on its own thread, one per frame whose row shows an attempt's step (the
        // tracking thread's steps are the frames it did not hand over; no step: the frame that took a map from
        // the worker and lost it at once).
        const std::string& step = row.at("init_step");
        const bool attempted = !step.empty() && step != "worker_busy" && step != "awaiting_map" && step != "submitted";
        EXPECT_EQ(one("initialisation", "initialise.attempt") != nullptr, attempted) << "frame " << f << " " << step;
        EXPECT_NE(step, "submitted") << "frame " << f << ": its attempt's step never reached frames.csv";
      }
      if (row.at("tracked") == "1" && row.at("method") != "init") {
        ++tracked;
        EXPECT_TRUE(one("tracking", "pose") != nullptr) << "frame " << f;
        EXPECT_TRUE(one("tracking", "match.local_map") != nullptr) << "frame " << f;
        EXPECT_TRUE(one("tracking", "keyframe_decision") != nullptr) << "frame " << f;
      }
      if (row.at("keyframe") == "1" && row.at("method") != "init") {
        ++keyframes;
        EXPECT_TRUE(one("tracking", "mapping.send") != nullptr) << "frame " << f;
        for (const char* step : {"insert_keyframe", "cull_points", "triangulate", "publish_snapshot"}) {
          EXPECT_TRUE(one(mapping_thread, step) != nullptr) << step << " of keyframe " << f;
        }
      }
    }
    EXPECT_GT(tracked, 50);
    EXPECT_GT(keyframes, 3);
    EXPECT_GT(initialising, 0);
    bool local_ba = false, initial_ba = false;
    for (const auto& [key, list] : slices) {
      local_ba |= std::get<0>(key) == mapping_thread && std::get<1>(key) == "local_ba";
      initial_ba |= std::get<0>(key) == mapping_thread && std::get<1>(key) == "initial_ba";
    }
    EXPECT_TRUE(local_ba && initial_ba);
    // One sample of each counter per tracked frame (the initialising frame included).
    std::map<std::string, int> counters;
    for (const nlohmann::json& e : trace["traceEvents"]) counters[e["name"]] += e["ph"] == "C";
    for (const char* c : {"inliers", "map_points", "mapping_backlog"}) {
      EXPECT_EQ(counters[c], stats["tracked_frames"].get<int>()) << c;
    }
    if (threads == 2) {
      const auto maps = stats["saliency"]["stage"]["maps"].get<std::size_t>();
      std::size_t traced = 0;
      for (const auto& [key, list] : slices) traced += std::get<0>(key) == "saliency" ? list.size() : 0;
      EXPECT_EQ(traced, maps);
    }
  }

  // A folder that does not exist is found before the first frame (exit 1, naming it).
  CliRun r = Attslam(sequence + " --out " + (dir / "missing").string() + " --trace " +
                     (dir / "no_folder" / "trace.json").string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("the folder " + (dir / "no_folder").string() + " does not exist"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "missing" / "trajectory.txt"));
  const std::string out = " --out " + (dir / "bad").string();
  r = Attslam(sequence + out + " --trace-capacity 4096");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--trace-capacity needs --trace"), std::string::npos) << r.out;
  r = Attslam(sequence + out + " --trace " + (dir / "t.json").string() + " --trace-capacity 10");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--trace-capacity: expected 1024"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "bad")) << "nothing runs on a bad command line";
  fs::remove_all(dir);
}

// --pin: each thread's core in stats.json, the tracking thread's pin applied; bad specs exit 2 naming the flag,
// the part, and for a folder taken as the spec where --pin goes.
TEST(RunCli, PinPlacesEachThreadAndSaysSo) {
  const fs::path dir = TempDir("pin");
  CliRun r = Attslam("--out " + (dir / "default").string() + " --max-frames 30 --pin");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  nlohmann::json pinning = ReadJson(dir / "default" / "stats.json")["pinning"];
  EXPECT_EQ(pinning, nlohmann::json::parse(R"({"tracking":0,"mapping":1,"saliency":1,"tracking_pin_status":"ok"})"));
  const std::string sequence = (dir / "default" / "sequence").string();
  r = Attslam(sequence + " --out " + (dir / "swapped").string() + " --max-frames 30 --pin tracking=1,mapping=0");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  pinning = ReadJson(dir / "swapped" / "stats.json")["pinning"];
  EXPECT_EQ(pinning["tracking"], 1);
  EXPECT_EQ(pinning["mapping"], 0);
  EXPECT_EQ(pinning["saliency"], 0);  // with mapping unless given
  r = Attslam(sequence + " --out " + (dir / "bad").string() + " --pin mapping=64");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--pin: mapping=64: this machine has cores 0 to"), std::string::npos) << r.out;
  r = Attslam(sequence + " --out " + (dir / "bad").string() + " --pin gpu=1");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("THREAD tracking, mapping or saliency, got 'gpu=1'"), std::string::npos) << r.out;
  r = Attslam("--pin " + sequence + " --out " + (dir / "bad").string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("put it after SEQUENCE_DIR"), std::string::npos) << r.out;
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
    const std::string trace_arg = (out / "trace.json").string();
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(ATTSLAM_BINARY, ATTSLAM_BINARY, "run", "--out", out_arg.c_str(), "--threads", "2", "--max-frames", "400",
          "--trace", trace_arg.c_str(), static_cast<char*>(nullptr));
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
  for (const char* f : {"trajectory.txt", "keyframes.txt", "frames.csv", "stats.json", "trace.json"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  std::ifstream in(out / "stats.json");
  std::stringstream s;
  s << in.rdbuf();
  const nlohmann::json stats = nlohmann::json::parse(s.str());
  EXPECT_EQ(stats["stopped_early"].get<bool>(), code == 130);
  EXPECT_GT(stats["frames"].get<int>(), 0);
  // The trace is written too, with a frame slice for every frame tracked before the signal.
  const nlohmann::json trace = ReadJson(out / "trace.json");
  int frame_slices = 0;
  for (const nlohmann::json& e : trace.at("traceEvents")) frame_slices += e.at("name") == "frame";
  EXPECT_EQ(frame_slices, stats["frames"].get<int>());
  fs::remove_all(dir);
}

}  // namespace
