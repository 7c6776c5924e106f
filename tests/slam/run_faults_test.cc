// `attslam run` when things go wrong on purpose: a frame whose image is truncated or gone, an output folder that
// cannot be made, a disk that fills while the outputs are written, SIGTERM and kill -9 at random moments.
// Every output left behind is checked by parsing it: either absent or whole, and stats.json only beside a complete
// set (runtime/slam/run.h, "Kill-safety").
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/io/tum.h"
#include "runtime/synth/synthesize.h"

namespace attslam {
namespace {

namespace fs = std::filesystem;

constexpr const char* kOutputs[] = {"trajectory.txt", "keyframes.txt", "frames.csv", "keyframe_entropy.csv",
                                    "stats.json"};

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A child `attslam run ARGS...` with stdout and stderr captured in files; optional limit on the size of any file
// it writes (RLIMIT_FSIZE: a write past it fails with EFBIG, as on a full disk; SIGXFSZ is ignored so the write
// returns the error instead of killing the process).
class Child {
 public:
  Child(const std::vector<std::string>& args, const fs::path& log_dir, rlim_t file_size_limit = RLIM_INFINITY)
      : log_(log_dir / "child.log") {
    pid_ = fork();
    if (pid_ != 0) return;
    if (file_size_limit != RLIM_INFINITY) {
      const rlimit lim{file_size_limit, file_size_limit};
      setrlimit(RLIMIT_FSIZE, &lim);
      signal(SIGXFSZ, SIG_IGN);
    }
    if (std::freopen(log_.c_str(), "w", stdout) == nullptr) _exit(126);
    dup2(fileno(stdout), fileno(stderr));
    std::vector<char*> argv{const_cast<char*>(ATTSLAM_BINARY), const_cast<char*>("run")};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(ATTSLAM_BINARY, argv.data());
    _exit(127);
  }
  // Exit code, or 128 + signal.
  int Wait() {
    int status = 0;
    if (waitpid(pid_, &status, 0) != pid_) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  void Signal(int sig) const { kill(pid_, sig); }
  std::string Log() const { return ReadText(log_); }

 private:
  pid_t pid_ = -1;
  fs::path log_;
};

// Rows of a CSV file, each checked to have the header's number of fields (a cut row fails).
std::vector<std::vector<std::string>> ReadCsvRows(const fs::path& p, std::vector<std::string>* header = nullptr) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::vector<std::string>> rows;
  std::size_t width = 0;
  for (bool first = true; std::getline(in, line); first = false) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    if (first) {
      width = fields.size();
      if (header != nullptr) *header = fields;
      continue;
    }
    EXPECT_EQ(fields.size(), width) << p << ": a row that is not whole: '" << line << "'";
    rows.push_back(fields);
  }
  EXPECT_FALSE(ReadText(p).empty() || ReadText(p).back() != '\n') << p << " does not end with a whole line";
  return rows;
}

// Checks every output in `out` that exists; returns how many exist. stats.json implies all the others.
int CheckOutputsAbsentOrWhole(const fs::path& out) {
  int present = 0;
  for (const char* name : kOutputs) present += fs::exists(out / name) ? 1 : 0;
  if (fs::exists(out / "trajectory.txt")) {
    const std::string text = ReadText(out / "trajectory.txt");
    // A run that tracked nothing writes the header alone, which the reader rejects as empty.
    if (text.find('\n') + 1 < text.size()) {
      const Result<Trajectory> t = io::ReadTumTrajectory(out / "trajectory.txt");
      EXPECT_TRUE(t.ok()) << t.status().message();
    }
  }
  if (fs::exists(out / "keyframes.txt")) {
    const std::string text = ReadText(out / "keyframes.txt");
    if (text.find('\n') + 1 < text.size()) {
      const Result<Trajectory> t = io::ReadTumTrajectory(out / "keyframes.txt");
      EXPECT_TRUE(t.ok()) << t.status().message();
    }
  }
  if (fs::exists(out / "frames.csv")) ReadCsvRows(out / "frames.csv");
  if (fs::exists(out / "keyframe_entropy.csv")) ReadCsvRows(out / "keyframe_entropy.csv");
  if (fs::exists(out / "stats.json")) {
    EXPECT_TRUE(nlohmann::json::accept(ReadText(out / "stats.json"))) << out / "stats.json";
    EXPECT_EQ(present, 5) << out << ": stats.json is written last, after every other output";
  }
  return present;
}

class RunFaults : public ::testing::Test {
 protected:
  // 6 s of the built-in flight from 20 s on (moving, so it initialises at once): 121 frames.
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() / ("attslam_run_faults_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    synth::SynthOptions o;
    o.out = *root_ / "seq";
    o.start_s = 20;
    o.duration_s = 6;
    const Result<synth::SynthResult> r = synth::Synthesize(o);
    ASSERT_TRUE(r.ok()) << r.status().message();
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  static fs::path Root() { return *root_; }
  // The wall time of an undisturbed 80-frame run into `out`.
  static double TimedRun(const fs::path& out) {
    const auto t0 = std::chrono::steady_clock::now();
    Child child({Seq().string(), "--out", out.string(), "--threads", "2", "--max-frames", "80"}, Root());
    EXPECT_EQ(child.Wait(), 0) << child.Log();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  static fs::path Seq() { return *root_ / "seq"; }
  // A copy of the sequence whose files can be broken.
  static fs::path CopyOfSequence(const std::string& name) {
    const fs::path dst = Root() / name;
    fs::remove_all(dst);
    fs::copy(Seq(), dst, fs::copy_options::recursive);
    return dst;
  }
  // The image file of frame i in a sequence folder (data.csv order).
  static fs::path ImageOf(const fs::path& seq, int i) {
    std::ifstream in(seq / "mav0" / "cam0" / "data.csv");
    std::string line;
    int k = -1;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      if (++k == i) return seq / "mav0" / "cam0" / "data" / line.substr(line.find(',') + 1);
    }
    return {};
  }

 private:
  static fs::path* root_;
};
fs::path* RunFaults::root_ = nullptr;

TEST_F(RunFaults, ATruncatedImageStopsTheRunWithItsNameAndEverythingBeforeItIsWritten) {
  const fs::path seq = CopyOfSequence("truncated");
  const fs::path image = ImageOf(seq, 50);
  fs::resize_file(image, 3000);
  const fs::path out = Root() / "out_truncated";
  Child child({seq.string(), "--out", out.string(), "--threads", "2"}, Root());
  const int code = child.Wait();
  const std::string log = child.Log();
  EXPECT_EQ(code, 1) << log;
  EXPECT_NE(log.find(image.filename().string()), std::string::npos) << log;
  EXPECT_NE(log.find("truncated PNG"), std::string::npos) << log;
  EXPECT_EQ(CheckOutputsAbsentOrWhole(out), 5);
  const nlohmann::json stats = nlohmann::json::parse(ReadText(out / "stats.json"));
  EXPECT_EQ(stats["frames"].get<int>(), 50) << "frames 0..49 were tracked";
  EXPECT_NE(stats["input_error"].get<std::string>().find(image.filename().string()), std::string::npos);
  EXPECT_EQ(ReadCsvRows(out / "frames.csv").size(), 50u);
}

TEST_F(RunFaults, SkipBadFramesSkipsAMissingAndATruncatedImageWithWarningsAndCountsThem) {
  // Synchronous (deterministic): the map is made at frame 80, so both bad frames come while tracking.
  const fs::path seq = CopyOfSequence("skip");
  const fs::path gone = ImageOf(seq, 95), cut = ImageOf(seq, 105);
  fs::remove(gone);
  fs::resize_file(cut, 2000);
  const fs::path out = Root() / "out_skip";
  // Without the flag, a listed image that is not there refuses the sequence, naming the line and the file.
  {
    Child strict({seq.string(), "--out", (Root() / "out_strict").string()}, Root());
    const int code = strict.Wait();
    EXPECT_EQ(code, 1);
    const std::string log = strict.Log();
    EXPECT_NE(log.find("data.csv:"), std::string::npos) << log;
    EXPECT_NE(log.find(gone.filename().string() + "' is listed but not found"), std::string::npos) << log;
  }
  Child child({seq.string(), "--out", out.string(), "--threads", "1", "--skip-bad-frames"}, Root());
  const int code = child.Wait();
  const std::string log = child.Log();
  EXPECT_EQ(code, 0) << log;
  EXPECT_NE(log.find("warning: frame 95 skipped: " + gone.string() + ": image file not found"), std::string::npos)
      << log;
  EXPECT_NE(log.find("warning: frame 105 skipped: " + cut.string() + ": truncated PNG"), std::string::npos) << log;
  ASSERT_EQ(CheckOutputsAbsentOrWhole(out), 5);
  const nlohmann::json stats = nlohmann::json::parse(ReadText(out / "stats.json"));
  EXPECT_EQ(stats["frames_skipped"].get<int>(), 2);
  EXPECT_EQ(stats["frames"].get<int>(), 119);
  ASSERT_EQ(stats["skipped"].size(), 2u);
  EXPECT_EQ(stats["skipped"][0]["frame"].get<int>(), 95);
  EXPECT_EQ(stats["skipped"][1]["frame"].get<int>(), 105);
  EXPECT_EQ(stats["input_error"].get<std::string>(), "");
  std::vector<std::string> header;
  const std::vector<std::vector<std::string>> rows = ReadCsvRows(out / "frames.csv", &header);
  ASSERT_EQ(rows.size(), 119u);
  ASSERT_EQ(header[0], "index");
  for (const std::vector<std::string>& row : rows) {
    EXPECT_NE(row[0], "95");
    EXPECT_NE(row[0], "105");
  }
  // Tracking went on across the gaps: every frame from the initialisation on was tracked.
  EXPECT_EQ(stats["initialized_at_frame"].get<int>(), 7) << stats.dump(2);
  EXPECT_EQ(stats["tracked_frames"].get<int>(), 121 - 7 - 2) << stats.dump(2);
}

TEST_F(RunFaults, AnOutputFolderThatCannotBeMadeFailsBeforeAnyFrame) {
  const fs::path file = Root() / "a_file";
  std::ofstream(file) << "not a folder\n";
  Child child({Seq().string(), "--out", (file / "out").string()}, Root());
  const int code = child.Wait();
  const std::string log = child.Log();
  EXPECT_EQ(code, 1) << log;
  EXPECT_NE(log.find("cannot create the output folder " + (file / "out").string() + ": Not a directory"),
            std::string::npos)
      << log;
  EXPECT_EQ(log.find("tracking"), std::string::npos) << "it failed before tracking: " << log;
}

TEST_F(RunFaults, ADiskThatFillsWhileWritingIsAnErrorNamingTheFileAndWhatWasWrittenIsWhole) {
  // 4 KB per file (synchronous run, so the same files every time): keyframes.txt (about 1.9 KB) and
  // keyframe_entropy.csv (1.2 KB) fit; trajectory.txt (114 tracked frames, about 18 KB), written first, and
  // frames.csv (121 rows, about 16 KB) do not. The error names the first file that failed; the others are still
  // tried, and what was written is whole.
  const fs::path out = Root() / "out_full";
  Child child({Seq().string(), "--out", out.string(), "--threads", "1"}, Root(), 4 * 1024);
  const int code = child.Wait();
  const std::string log = child.Log();
  EXPECT_EQ(code, 1) << log;
  EXPECT_NE(log.find("writing the outputs: " + (out / "trajectory.txt").string() + ": write failed: File too large"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("stats.json was not written"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out / "trajectory.txt"));
  EXPECT_FALSE(fs::exists(out / "frames.csv"));
  EXPECT_FALSE(fs::exists(out / "stats.json"));
  EXPECT_TRUE(fs::exists(out / "keyframes.txt"));
  EXPECT_TRUE(fs::exists(out / "keyframe_entropy.csv"));
  EXPECT_EQ(CheckOutputsAbsentOrWhole(out), 2);
  for (const fs::directory_entry& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << "left behind: " << e.path();
  }
}

TEST_F(RunFaults, ACorruptModelFileIsAnErrorNamingItBeforeAnyOutputIsTouched) {
  const fs::path models = Root() / "models";
  fs::create_directories(models);
  const fs::path shipped = fs::path(ATTSLAM_SOURCE_DIR) / "quantized_models" / "salnavnet";
  for (const char* f : {"salnavnet_lite_int8.safetensors", "salnavnet_lite_f32.safetensors"}) {
    fs::copy_file(shipped / f, models / f, fs::copy_options::overwrite_existing);
  }
  fs::resize_file(models / "salnavnet_lite_int8.safetensors", 1000);  // cut inside its tensors
  const fs::path out = Root() / "out_model";
  fs::create_directories(out);
  std::ofstream(out / "stats.json") << "{\"from\": \"the previous run\"}\n";
  Child child({Seq().string(), "--out", out.string(), "--saliency", "salnavnet", "--model-dir", models.string()},
              Root());
  const int code = child.Wait();
  const std::string log = child.Log();
  EXPECT_EQ(code, 1) << log;
  EXPECT_NE(log.find((models / "salnavnet_lite_int8.safetensors").string()), std::string::npos) << log;
  EXPECT_EQ(ReadText(out / "stats.json"), "{\"from\": \"the previous run\"}\n") << "a run that never started "
                                                                                   "leaves the folder as it was";
}

// The moments are drawn from a fixed seed over the span of an undisturbed run, so the test is the same every time
// while the moments fall where they fall in the run (before tracking, mid-run, while writing, after the end).
std::vector<double> KillMoments(int n, double span_s, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.1 * span_s);
  std::vector<double> t(static_cast<std::size_t>(n));
  for (double& x : t) x = u(rng);
  return t;
}

TEST_F(RunFaults, KillNineAtTwentyRandomMomentsLeavesEveryOutputAbsentOrWhole) {
  const fs::path previous = Root() / "out_previous";
  const double span_s = TimedRun(previous);
  // The previous run's files carry an old modification time, to tell them from the killed run's own.
  const auto old_time = fs::last_write_time(previous / "stats.json") - std::chrono::hours(24 * 365);
  int complete = 0, none = 0, previous_kept = 0;
  for (const double at : KillMoments(20, span_s, 19)) {
    SCOPED_TRACE("kill -9 after " + std::to_string(at) + " s of " + std::to_string(span_s));
    const fs::path out = Root() / "out_kill";
    fs::remove_all(out);
    fs::copy(previous, out, fs::copy_options::recursive);
    for (const char* name : kOutputs) fs::last_write_time(out / name, old_time);
    Child child({Seq().string(), "--out", out.string(), "--threads", "2", "--max-frames", "80"}, Root());
    std::this_thread::sleep_for(std::chrono::duration<double>(at));
    child.Signal(SIGKILL);
    const int code = child.Wait();
    EXPECT_TRUE(code == 128 + SIGKILL || code == 0) << code;
    // Killed before it cleared the folder, the previous run's set is intact; killed while clearing it (stats.json
    // goes first), a part of it without stats.json; after, none of it. Never files of both runs.
    int old_files = 0, new_files = 0;
    for (const char* name : kOutputs) {
      if (!fs::exists(out / name)) continue;
      (fs::last_write_time(out / name) == old_time ? old_files : new_files) += 1;
    }
    EXPECT_TRUE(old_files == 0 || new_files == 0)
        << old_files << " files of the previous run beside " << new_files << " of this one";
    if (fs::exists(out / "stats.json") && fs::last_write_time(out / "stats.json") == old_time) {
      EXPECT_EQ(old_files, 5) << "the previous run's stats.json beside a partial set";
    }
    const int present = CheckOutputsAbsentOrWhole(out);
    previous_kept += old_files == 5 ? 1 : 0;
    complete += present == 5 && old_files == 0 ? 1 : 0;
    none += present == 0 ? 1 : 0;
  }
  std::printf(
      "kill -9: of 20 runs, %d were killed before clearing the previous run's outputs, %d left a complete "
      "set of their own, %d left nothing, %d a whole part\n",
      previous_kept, complete, none, 20 - previous_kept - complete - none);
}

TEST_F(RunFaults, SigtermAtRandomMomentsStopsAndWritesACompleteSet) {
  const double span_s = TimedRun(Root() / "out_timed_term");
  for (const double at : KillMoments(5, span_s, 23)) {
    SCOPED_TRACE("SIGTERM after " + std::to_string(at) + " s of " + std::to_string(span_s));
    const fs::path out = Root() / "out_term";
    fs::remove_all(out);
    Child child({Seq().string(), "--out", out.string(), "--threads", "2", "--max-frames", "80"}, Root());
    std::this_thread::sleep_for(std::chrono::duration<double>(at));
    child.Signal(SIGTERM);
    const int code = child.Wait();
    // 130: stopped part-way, outputs written; 0: it had finished; 128 + SIGTERM: the signal came before the
    // process blocked it (the first milliseconds), when there is nothing to write yet.
    ASSERT_TRUE(code == 130 || code == 0 || code == 128 + SIGTERM) << code << "\n" << child.Log();
    const int present = CheckOutputsAbsentOrWhole(out);
    if (code == 128 + SIGTERM) {
      EXPECT_EQ(present, 0);
      continue;
    }
    ASSERT_EQ(present, 5) << child.Log();
    const nlohmann::json stats = nlohmann::json::parse(ReadText(out / "stats.json"));
    EXPECT_EQ(stats["stopped_early"].get<bool>(), code == 130);
    EXPECT_EQ(ReadCsvRows(out / "frames.csv").size(), stats["frames"].get<std::size_t>());
  }
}

}  // namespace
}  // namespace attslam
