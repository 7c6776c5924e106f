// `attslam compare` through the built binary (its runs are children of /proc/self/exe, so it cannot run inside the
// test process): on a short rendered sequence the table's numbers are the medians of the runs' own stats.json; a
// failed run is marked and the others go on; bad input stops before any run and writes nothing.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include <nlohmann/json.hpp>

#include "runtime/apps/child_process.h"
#include "runtime/apps/compare_plan.h"
#include "runtime/synth/synthesize.h"

namespace attslam::cli {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Ran {
  int code = -1;
  std::string out, err;
};

class CompareCli : public ::testing::Test {
 protected:
  void SetUp() override {
    // Per test: ctest runs each test as its own process, two at a time.
    root_ = fs::path(::testing::TempDir()) / ("attslam_compare_cli_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  void Render(const fs::path& out, double seconds) {
    synth::SynthOptions o;
    o.out = out;
    o.duration_s = seconds;
    o.texture_size = 256;
    ASSERT_TRUE(synth::Synthesize(o).ok());
  }
  Ran Compare(const std::vector<std::string>& args) {
    std::vector<std::string> words = {"compare"};
    words.insert(words.end(), args.begin(), args.end());
    ChildCommand c{ATTSLAM_BINARY, words, root_ / "compare_stdout.txt", root_ / "compare_stderr.txt"};
    Result<ChildExit> exit = RunChild(c);
    Ran r;
    if (!exit.ok()) return r;
    r.code = exit->exit_code;
    r.out = Read(c.stdout_file);
    r.err = Read(c.stderr_file);
    return r;
  }
  fs::path root_;
};

nlohmann::json Stats(const fs::path& out, const std::string& config, int run) {
  return nlohmann::json::parse(Read(out / "runs" / "seq" / config / ("run" + std::to_string(run)) / "stats.json"));
}

// The median of two runs, as the table takes it: the mean of the two.
double MedianOfTwo(double a, double b) {
  return 0.5 * (a + b);
}

TEST_F(CompareCli, TableIsTheMedianOfTheRunsOwnStats) {
  Render(root_ / "seq", 6.0);  // 121 frames
  const fs::path out = root_ / "out";
  const Ran r = Compare({(root_ / "seq").string(), "--out", out.string(), "--runs", "2", "--threads", "1", "--sources",
                         "none,centre", "--max-frames", "120"});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::is_regular_file(out / "compare.md"));
  ASSERT_TRUE(fs::is_regular_file(out / "compare.csv"));
  const nlohmann::json table = nlohmann::json::parse(Read(out / "compare.json"));
  EXPECT_EQ(table["threads"], 1);
  EXPECT_EQ(table["runs_per_config"], 2);
  EXPECT_EQ(table["max_frames"], 120);
  ASSERT_EQ(table["rows"].size(), 2u);
  ASSERT_EQ(table["runs"].size(), 4u);

  // Every number of a row against the two stats.json it summarises.
  const char* configs[] = {"none_off", "centre_off"};
  double time[2] = {};
  for (int c = 0; c < 2; ++c) {
    const nlohmann::json& row = table["rows"][c];
    SCOPED_TRACE(configs[c]);
    EXPECT_EQ(row["sequence"], "seq");
    EXPECT_EQ(row["source"], c == 0 ? "none" : "centre");
    EXPECT_EQ(row["entropy"], "off");
    EXPECT_EQ(row["runs"], 2);
    EXPECT_EQ(row["failed"], 0);
    const nlohmann::json s0 = Stats(out, configs[c], 0), s1 = Stats(out, configs[c], 1);
    EXPECT_EQ(s0["frames"], 120);
    ASSERT_TRUE(s0.contains("ate") && s0["ate"].contains("rmse_m")) << s0.dump();
    const double rmse0 = s0["ate"]["rmse_m"], rmse1 = s1["ate"]["rmse_m"];
    EXPECT_DOUBLE_EQ(row["ate_rmse_m"]["median"].get<double>(), MedianOfTwo(rmse0, rmse1));
    EXPECT_DOUBLE_EQ(row["ate_rmse_m"]["min"].get<double>(), std::min(rmse0, rmse1));
    EXPECT_DOUBLE_EQ(row["ate_rmse_m"]["max"].get<double>(), std::max(rmse0, rmse1));
    EXPECT_DOUBLE_EQ(row["ate_mean_m"]["median"].get<double>(),
                     MedianOfTwo(s0["ate"]["mean_m"].get<double>(), s1["ate"]["mean_m"].get<double>()));
    time[c] = MedianOfTwo(s0["tracking_time_ms"]["mean"].get<double>(), s1["tracking_time_ms"]["mean"].get<double>());
    EXPECT_DOUBLE_EQ(row["mean_tracking_ms"]["median"].get<double>(), time[c]);
    EXPECT_DOUBLE_EQ(row["keyframes"]["median"].get<double>(),
                     MedianOfTwo(s0["keyframes"].get<double>(), s1["keyframes"].get<double>()));
    EXPECT_DOUBLE_EQ(
        row["tracked_ratio"]["median"].get<double>(),
        MedianOfTwo(s0["tracked_ratio_after_init"].get<double>(), s1["tracked_ratio_after_init"].get<double>()));
    EXPECT_DOUBLE_EQ(row["resets"]["median"].get<double>(),
                     MedianOfTwo(s0["resets"].get<double>(), s1["resets"].get<double>()));
    ASSERT_TRUE(s0["entropy"]["beta"].is_number()) << s0["entropy"].dump();
    EXPECT_DOUBLE_EQ(row["beta"]["median"].get<double>(),
                     MedianOfTwo(s0["entropy"]["beta"].get<double>(), s1["entropy"]["beta"].get<double>()));
    EXPECT_EQ(s0["saliency"]["source"], c == 0 ? "none" : "centre");
  }
  EXPECT_DOUBLE_EQ(table["rows"][0]["p_i"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(table["rows"][1]["p_i"].get<double>(), (time[0] - time[1]) / time[0]);
  // --threads 1 is deterministic: both runs of a configuration give the same trajectory.
  EXPECT_EQ(table["rows"][0]["ate_rmse_m"]["min"], table["rows"][0]["ate_rmse_m"]["max"]);
  EXPECT_DOUBLE_EQ(table["averages"][1]["mean_tracking_ms"]["median"].get<double>(), time[1]);

  // Round 0 starts with the first configuration, round 1 with the second; one progress line per run.
  const std::size_t first = r.err.find("[1/4] seq none/off run 0: ATE "),
                    second = r.err.find("[2/4] seq centre/off run 0"), third = r.err.find("[3/4] seq centre/off run 1"),
                    fourth = r.err.find("[4/4] seq none/off run 1");
  EXPECT_NE(first, std::string::npos) << r.err;
  EXPECT_LT(first, second);
  EXPECT_LT(second, third);
  EXPECT_LT(third, fourth);
  EXPECT_NE(fourth, std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" ms/frame"), std::string::npos);

  const std::string md = Read(out / "compare.md");
  EXPECT_EQ(r.out, md);  // the table is printed too
  // The side-by-side page of run 0 of each configuration, the baseline first (attslam report).
  const std::string page = Read(out / "report_seq.html");
  const std::size_t baseline = page.find("\"label\":\"none / entropy off\""),
                    centre = page.find("\"label\":\"centre / entropy off\"");
  EXPECT_NE(centre, std::string::npos);
  EXPECT_LT(baseline, centre);
  EXPECT_NE(r.err.find("attslam compare: wrote " + (out / "report_seq.html").string()), std::string::npos) << r.err;
  EXPECT_NE(md.find("| seq | none | off | "), std::string::npos) << md;
  EXPECT_NE(md.find("| average | centre | off | "), std::string::npos) << md;
  EXPECT_NE(md.find("- `attslam run --threads 1`, 2 runs per configuration, the first 120 frames\n"),
            std::string::npos);
  EXPECT_EQ(md.find("Failed runs"), std::string::npos);
  const std::string csv = Read(out / "compare.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);  // header, two rows, two averages
  EXPECT_EQ(csv.find("seq,none,off,2,0,"), csv.find('\n') + 1) << csv;
}

TEST_F(CompareCli, AFailedRunIsMarkedAndTheOthersGoOn) {
  Render(root_ / "seq", 0.5);                    // 11 frames
  fs::create_directories(root_ / "empty_maps");  // passes the up-front check, fails at the first frame
  const fs::path out = root_ / "out";
  const std::string maps = "maps:" + (root_ / "empty_maps").string();
  const Ran r = Compare(
      {(root_ / "seq").string(), "--out", out.string(), "--runs", "1", "--threads", "1", "--sources", "none," + maps});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("1 of 2 runs failed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("FAILED (exit 1)"), std::string::npos) << r.err;
  const nlohmann::json table = nlohmann::json::parse(Read(out / "compare.json"));
  ASSERT_EQ(table["runs"].size(), 2u);
  EXPECT_EQ(table["runs"][0]["ok"], true);
  EXPECT_EQ(table["runs"][1]["ok"], false);
  EXPECT_EQ(table["runs"][1]["exit_code"], 1);
  const std::string error = table["runs"][1]["error"];
  EXPECT_NE(error.find("attslam run"), std::string::npos) << error;  // the child's own message
  EXPECT_EQ(table["rows"][0]["failed"], 0);
  EXPECT_EQ(table["rows"][1]["failed"], 1);
  EXPECT_TRUE(table["rows"][1]["mean_tracking_ms"]["median"].is_null());
  const std::string md = Read(out / "compare.md");
  EXPECT_NE(md.find("| 1/1 |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("## Failed runs\n\n- seq " + maps + "/off run 0: exit 1: "), std::string::npos) << md;
  // The failed run's own files are kept for a look.
  const std::string tail = Read(out / "runs" / "seq" / (FolderName(maps) + "_off") / "run0" / "stderr.txt");
  EXPECT_NE(tail.find("attslam run"), std::string::npos) << tail;
}

TEST_F(CompareCli, BadInputStopsBeforeAnyRunAndWritesNothing) {
  const fs::path out = root_ / "out";
  const fs::path seq = root_ / "no_such_sequence";
  Ran r = Compare({seq.string(), "--out", out.string(), "--sources", "none,salience"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("attslam compare: invalid argument: --sources"), std::string::npos) << r.err;
  r = Compare({seq.string(), "--out", out.string(), "--entropy", "off,sometimes"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--entropy: expected a list of off, veto, trigger, both; got 'sometimes'"), std::string::npos)
      << r.err;
  r = Compare({seq.string(), "--out", out.string(), "--sources", "none,centre"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("sequence folder " + seq.string() + " does not exist"), std::string::npos) << r.err;
  r = Compare({seq.string(), "--out", out.string(), "--runs", "two"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--runs"), std::string::npos) << r.err;
  r = Compare({"--out", out.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(out));  // not even the folder
  EXPECT_EQ(Compare({"--help"}).code, 0);
}

}  // namespace
}  // namespace attslam::cli
