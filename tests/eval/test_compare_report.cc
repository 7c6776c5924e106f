// The files of `attslam compare` for a hand-built two-row table, byte for byte, and the reading of stats.json.
#include "runtime/eval/compare_report.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace attslam::eval {
namespace {

// One sequence; the baseline, and a maps: source whose folder has a comma and a pipe (CSV quoting, Markdown
// escaping) with the entropy veto, one of whose two runs failed.
CompareTable TwoRowTable() {
  CompareTable t;
  t.sequences = {"seq"};
  t.configs = {{"none", "off"}, {"maps:a,b|c", "veto"}};
  RunRecord base;
  base.ok = true;
  base.metrics = {0.0123, 0.0100, 12.5, 30, 0.98, 0, std::nullopt};
  RunRecord failed;
  failed.config = 1;
  failed.exit_code = 2;
  failed.error = "attslam run: invalid argument: --entropy\nsecond line\n";
  RunRecord att;
  att.config = 1;
  att.run = 1;
  att.ok = true;
  att.metrics = {0.02, 0.015, 13.75, 31, 1.0, 1, 7.7};
  t.runs = {base, failed, att};
  BuildCompareRows(t);
  return t;
}

CompareHeader Header() {
  CompareHeader h;
  h.version = "0.1.0";
  h.cpu_model = "Test CPU";
  h.threads = 2;
  h.runs = 2;
  h.max_frames = 120;
  h.saliency_floor = 64.0;
  return h;
}

TEST(CompareReport, MarkdownTable) {
  const std::string expected =
      "# attslam compare\n"
      "\n"
      "- attslam 0.1.0 (the version `attslam --version` prints; the build records no commit)\n"
      "- CPU: Test CPU\n"
      "- `attslam run --threads 2`, 2 runs per configuration, the first 120 frames, --saliency-floor 64\n"
      "\n"
      "Medians over the runs that finished; ATE (Sim(3), metres) as median [min, max]. Tracking time is the mean\n"
      "per frame (total / frames). P_i = (T_ref - T) / T_ref and gamma = log(beta_ref / beta) compare a row with\n"
      "the baseline of its sequence: `none`/`off` when it was run, else `none` with the row's entropy mode. The\n"
      "paper's gamma formula says log2, its table's numbers are log10: both are given. The average rows are the\n"
      "mean over the sequences, n/a when a sequence has no value.\n"
      "\n"
      "| sequence | source | entropy | ATE RMSE (m) | ATE mean (m) | tracking (ms/frame) | P_i | keyframes | beta | "
      "gamma (log2) | gamma (log10) | tracked | resets | failed |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
      "| seq | none | off | 0.0123 [0.0123, 0.0123] | 0.0100 [0.0100, 0.0100] | 12.50 | +0.0 % | 30 | n/a | n/a | "
      "n/a | 98.0 % | 0 | 0/1 |\n"
      "| seq | maps:a,b\\|c | veto | 0.0200 [0.0200, 0.0200] | 0.0150 [0.0150, 0.0150] | 13.75 | -10.0 % | 31 | "
      "7.7000 | n/a | n/a | 100.0 % | 1 | 1/2 |\n"
      "| average | none | off | 0.0123 [0.0123, 0.0123] | 0.0100 [0.0100, 0.0100] | 12.50 | +0.0 % | 30 | n/a | "
      "n/a | n/a | 98.0 % | 0 | 0/1 |\n"
      "| average | maps:a,b\\|c | veto | 0.0200 [0.0200, 0.0200] | 0.0150 [0.0150, 0.0150] | 13.75 | -10.0 % | 31 | "
      "7.7000 | n/a | n/a | 100.0 % | 1 | 1/2 |\n"
      "\n"
      "## Failed runs\n"
      "\n"
      "- seq maps:a,b|c/veto run 0: exit 2: attslam run: invalid argument: --entropy / second line\n";
  EXPECT_EQ(CompareMarkdown(Header(), TwoRowTable()), expected);
}

TEST(CompareReport, MarkdownHeaderForEveryFrameAndOneRun) {
  CompareHeader h = Header();
  h.runs = 1;
  h.max_frames = -1;
  h.saliency_floor.reset();
  const std::string md = CompareMarkdown(h, TwoRowTable());
  EXPECT_NE(md.find("- `attslam run --threads 2`, 1 run per configuration, every frame\n\n"), std::string::npos) << md;
}

TEST(CompareReport, CsvTable) {
  const std::string expected =
      "sequence,source,entropy,runs,failed,ate_rmse_m_median,ate_rmse_m_min,ate_rmse_m_max,ate_mean_m_median,"
      "ate_mean_m_min,ate_mean_m_max,mean_tracking_ms_median,p_i,keyframes_median,beta_median,gamma_log2,"
      "gamma_log10,tracked_ratio_median,resets_median\n"
      "seq,none,off,1,0,0.0123,0.0123,0.0123,0.01,0.01,0.01,12.5,0,30,,,,0.98,0\n"
      "seq,\"maps:a,b|c\",veto,2,1,0.02,0.02,0.02,0.015,0.015,0.015,13.75,-0.1,31,7.7,,,1,1\n"
      "average,none,off,1,0,0.0123,0.0123,0.0123,0.01,0.01,0.01,12.5,0,30,,,,0.98,0\n"
      "average,\"maps:a,b|c\",veto,2,1,0.02,0.02,0.02,0.015,0.015,0.015,13.75,-0.1,31,7.7,,,1,1\n";
  EXPECT_EQ(CompareCsv(TwoRowTable()), expected);
}

TEST(CompareReport, JsonHasTheRowsWithNullsAndEveryRun) {
  const nlohmann::json j = nlohmann::json::parse(CompareJson(Header(), TwoRowTable()));
  EXPECT_EQ(j["attslam_version"], "0.1.0");
  EXPECT_EQ(j["cpu_model"], "Test CPU");
  EXPECT_EQ(j["threads"], 2);
  EXPECT_EQ(j["runs_per_config"], 2);
  EXPECT_EQ(j["max_frames"], 120);
  EXPECT_EQ(j["saliency_floor"], 64.0);
  ASSERT_EQ(j["rows"].size(), 2u);
  ASSERT_EQ(j["averages"].size(), 2u);
  const nlohmann::json& att = j["rows"][1];
  EXPECT_EQ(att["source"], "maps:a,b|c");
  EXPECT_EQ(att["entropy"], "veto");
  EXPECT_EQ(att["failed"], 1);
  EXPECT_EQ(att["ate_rmse_m"]["median"], 0.02);
  EXPECT_EQ(att["ate_rmse_m"]["count"], 1);
  EXPECT_NEAR(att["p_i"].get<double>(), -0.1, 1e-15);
  EXPECT_TRUE(att["gamma_log2"].is_null());
  EXPECT_TRUE(j["rows"][0]["beta"]["median"].is_null());
  EXPECT_EQ(j["averages"][0]["sequence"], "average");
  ASSERT_EQ(j["runs"].size(), 3u);
  EXPECT_EQ(j["runs"][1]["ok"], false);
  EXPECT_EQ(j["runs"][1]["exit_code"], 2);
  EXPECT_EQ(j["runs"][1]["error"], "attslam run: invalid argument: --entropy\nsecond line\n");
  EXPECT_FALSE(j["runs"][1].contains("mean_tracking_ms"));
  EXPECT_EQ(j["runs"][2]["mean_tracking_ms"], 13.75);
  EXPECT_EQ(j["runs"][2]["beta"], 7.7);
  EXPECT_TRUE(j["runs"][0]["beta"].is_null());
}

// The shape runtime/slam/run.cc writes, cut to the keys compare reads and a few it does not.
constexpr const char* kStats = R"({
  "frames": 120, "keyframes": 9, "resets": 1, "tracked_ratio_after_init": 0.975,
  "tracking_time_ms": {"mean": 11.81, "median": 11.2, "total": 1417.2},
  "ate": {"rmse_m": 0.0123, "mean_m": 0.0101, "pairs": 117, "alignment": "sim3"}
})";

TEST(CompareReport, ParseRunStatsReadsTheKeysOfRunCc) {
  Result<RunMetrics> m = ParseRunStats(kStats, "run0/stats.json");
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_DOUBLE_EQ(m->mean_tracking_ms, 11.81);
  EXPECT_DOUBLE_EQ(m->keyframes, 9);
  EXPECT_DOUBLE_EQ(m->resets, 1);
  EXPECT_DOUBLE_EQ(m->tracked_ratio, 0.975);
  EXPECT_DOUBLE_EQ(*m->ate_rmse_m, 0.0123);
  EXPECT_DOUBLE_EQ(*m->ate_mean_m, 0.0101);
  EXPECT_FALSE(m->beta);  // no "entropy" key: null
}

TEST(CompareReport, ParseRunStatsOptionalKeys) {
  nlohmann::json j = nlohmann::json::parse(kStats);
  j["entropy"] = {{"beta", 19.4524}};
  EXPECT_DOUBLE_EQ(*ParseRunStats(j.dump(), "s").value().beta, 19.4524);
  j["entropy"] = {{"beta", nullptr}};
  EXPECT_FALSE(ParseRunStats(j.dump(), "s").value().beta);
  j["entropy"] = nlohmann::json::object();
  EXPECT_FALSE(ParseRunStats(j.dump(), "s").value().beta);
  // A failed evaluation leaves {"error": ...}; no ground truth leaves no "ate" at all.
  j["ate"] = {{"error", "no overlap"}};
  EXPECT_FALSE(ParseRunStats(j.dump(), "s").value().ate_rmse_m);
  j.erase("ate");
  EXPECT_FALSE(ParseRunStats(j.dump(), "s").value().ate_mean_m);
}

TEST(CompareReport, ParseRunStatsErrorsNameTheFileAndTheKey) {
  nlohmann::json j = nlohmann::json::parse(kStats);
  j.erase("keyframes");
  Result<RunMetrics> missing = ParseRunStats(j.dump(), "out/run0/stats.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kParseError);
  EXPECT_NE(missing.status().message().find("out/run0/stats.json"), std::string::npos);
  EXPECT_NE(missing.status().message().find("'keyframes'"), std::string::npos);
  j = nlohmann::json::parse(kStats);
  j["tracking_time_ms"]["mean"] = "fast";
  EXPECT_NE(ParseRunStats(j.dump(), "s").status().message().find("'mean' is not a number"), std::string::npos);
  j = nlohmann::json::parse(kStats);
  j["entropy"] = {{"beta", "big"}};
  EXPECT_FALSE(ParseRunStats(j.dump(), "s").ok());
  EXPECT_FALSE(ParseRunStats("{\"frames\": 1,", "s").ok());  // cut short
  EXPECT_FALSE(ParseRunStats("[1, 2]", "s").ok());
  EXPECT_FALSE(ParseRunStats("", "s").ok());
}

TEST(CompareReport, CpuModelName) {
  EXPECT_EQ(CpuModelName("processor\t: 0\nvendor_id\t: AuthenticAMD\nmodel name\t: AMD EPYC 7B13\nflags : x\n"
                         "processor\t: 1\nmodel name\t: other\n"),
            "AMD EPYC 7B13");
  EXPECT_EQ(CpuModelName("processor\t: 0\nBogoMIPS\t: 108.00\nCPU part\t: 0xd08\n\nHardware\t: BCM2835\n"
                         "Model\t\t: Raspberry Pi 4 Model B Rev 1.4\n"),
            "Raspberry Pi 4 Model B Rev 1.4");
  EXPECT_EQ(CpuModelName("processor\t: 0\nHardware\t: BCM2835\n"), "BCM2835");
  EXPECT_EQ(CpuModelName(""), "unknown");
  EXPECT_EQ(CpuModelName("model name\t:   \n"), "unknown");
}

}  // namespace
}  // namespace attslam::eval
