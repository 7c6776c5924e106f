// Reading run folders (what is accepted, and the errors for what is not) and the page built from them.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "runtime/report/html_report.h"
#include "runtime/report/run_folder.h"
#include "runtime/slam/run.h"

namespace attslam::report {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("attslam_report_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void Write(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

constexpr const char* kFramesHeader =
    "index,timestamp_ns,state,tracked,map_id,method,keyframe,matches,local_map_points,orb_ms,matching_ms,pose_ms,"
    "keyframe_ms,mapping_ms,total_ms,saliency_ms,saliency_age,entropy_h,entropy_alpha,init_step,init_reference,"
    "init_matches,init_parallax_deg,init_h_ratio,init_failure,dropped_before,queue_wait_ms,latency_ms,map_keyframes,"
    "map_points\n";

// A run folder as `attslam run` writes it, three frames, with ground truth; `total_ms` is every frame's
// tracking time.
fs::path MakeRun(const std::string& name, double total_ms, double beta, double ate) {
  const fs::path dir = FreshDir(name);
  const std::string t = std::to_string(total_ms);
  Write(dir / "frames.csv", std::string(kFramesHeader) + "0,1000000000,not_initialized,0,0,,0,0,0,1,0,0,0,0," + t +
                                ",0,-1,,,reference_set,0,0,,,,,,,0,0\n" +
                                "1,1050000000,ok,1,0,init,1,300,0,1,1,0.5,0,0," + t + ",0,-1,,,,,,,,,,,,2,250\n" +
                                "2,1100000000,ok,1,0,motion,0,290,400,1,1,0.5,0.01,0," + t +
                                ",0,-1,1.5,0.4,,,,,,,,,,2,251\n");
  Write(dir / "ate.csv",
        "timestamp_ns,gt_x,gt_y,gt_z,est_x,est_y,est_z,error_m\n"
        "1050000000,0,0,0,0.001,0,0,0.001\n1100000000,0.1,0,0,0.1,0.002,0,0.002\n");
  Write(dir / "stats.json",
        "{\"format\": \"attslam-run\", \"format_version\": " + std::to_string(slam::kRunFormatVersion) +
            ", \"frames\": 3, \"keyframes\": 2, \"tracked_ratio_after_init\": 1.0, \"resets\": 0, " +
            "\"tracking_time_ms\": {\"total\": " + std::to_string(3 * total_ms) + ", \"mean\": " + t +
            ", \"median\": " + t + ", \"p99\": " + t + ", \"max\": " + t + "}, " +
            "\"entropy\": {\"beta\": " + std::to_string(beta) + "}, \"ate\": {\"rmse_m\": " + std::to_string(ate) +
            "}, \"saliency\": {\"source\": \"none\"}}");
  return dir;
}

TEST(ReadRunFolder, ReadsTheColumnsThePageDraws) {
  const fs::path dir = MakeRun("columns", 4.0, 20.0, 0.01);
  Result<nlohmann::json> run = ReadRunFolder(dir);
  ASSERT_TRUE(run.ok()) << run.status().message();
  const nlohmann::json& f = (*run)["frames"];
  ASSERT_EQ(f["index"].size(), 3u);
  EXPECT_EQ(f["t_s"][0], 0.0);  // seconds from the first frame
  EXPECT_DOUBLE_EQ(f["t_s"][2].get<double>(), 0.1);
  EXPECT_EQ(f["state"][1], "ok");
  EXPECT_EQ(f["keyframe"][1], 1.0);
  EXPECT_EQ(f["map_points"][2], 251.0);
  EXPECT_TRUE(f["latency_ms"][0].is_null());  // an empty field: no value, not zero
  const nlohmann::json& a = (*run)["ate"];
  ASSERT_EQ(a["error_m"].size(), 2u);
  EXPECT_DOUBLE_EQ(a["t_s"][0].get<double>(), 0.05);  // on the frames' clock
  EXPECT_DOUBLE_EQ(a["est_y"][1].get<double>(), 0.002);
  EXPECT_EQ((*run)["label"], "attslam_report_columns_" + std::to_string(::getpid()) + " (saliency none)");
  EXPECT_TRUE((*run)["overlays"].empty());
  fs::remove_all(dir);
}

TEST(ReadRunFolder, ANonRunAnOlderRunAndBrokenFilesAreClearErrors) {
  const fs::path dir = MakeRun("errors", 4.0, 20.0, 0.01);
  auto error_of = [&] { return ReadRunFolder(dir).status().message(); };

  EXPECT_NE(ReadRunFolder(dir / "nothing_here").status().message().find("is not a folder"), std::string::npos);
  const fs::path empty = FreshDir("empty");
  const std::string not_run = ReadRunFolder(empty).status().message();
  EXPECT_NE(not_run.find("is not a run folder: it has no stats.json"), std::string::npos) << not_run;

  Write(dir / "stats.json", "{\"frames\": 3, \"keyframes\": 2, \"tracking_time_ms\": {}}");  // before format 1
  EXPECT_NE(error_of().find("no \"format_version\": written by an attslam older"), std::string::npos) << error_of();
  Write(dir / "stats.json", "{\"format\": \"attslam-run\", \"format_version\": 99}");
  EXPECT_NE(error_of().find("run format version 99, this attslam reads version 1 (a newer attslam wrote it)"),
            std::string::npos)
      << error_of();
  Write(dir / "stats.json", "{\"format\": \"attslam-run\", \"format_vers");
  EXPECT_NE(error_of().find("stats.json: not a JSON object"), std::string::npos) << error_of();

  const fs::path good = MakeRun("errors2", 4.0, 20.0, 0.01);
  Write(good / "frames.csv", "index,timestamp_ns,state\n0,1,ok\n");
  std::string e = ReadRunFolder(good).status().message();
  EXPECT_NE(e.find("frames.csv:1: no column 'tracked'"), std::string::npos) << e;
  Write(good / "frames.csv", std::string(kFramesHeader) + "0,1000,ok,1,0,,0,0,0,fast,0,0,0,0,1,0,-1,,,,,,,,,,,,0,0\n");
  e = ReadRunFolder(good).status().message();
  EXPECT_NE(e.find("frames.csv:2: column 'orb_ms': expected a number, got 'fast'"), std::string::npos) << e;
  Write(good / "frames.csv", std::string(kFramesHeader) + "0,1000,ok\n");
  e = ReadRunFolder(good).status().message();
  EXPECT_NE(e.find("frames.csv:2: expected 30 fields as in the header, got 3"), std::string::npos) << e;

  const fs::path overlay = MakeRun("overlay", 4.0, 20.0, 0.01);
  Write(overlay / "stats.json",
        "{\"format\": \"attslam-run\", \"format_version\": 1, \"frames\": 3, \"keyframes\": 2, "
        "\"tracked_ratio_after_init\": 1.0, \"resets\": 0, \"tracking_time_ms\": {\"mean\": 4.0}, "
        "\"saliency\": {\"source\": \"centre\", \"keyframe_overlays\": "
        "[{\"frame\": 1, \"file\": \"saliency_keyframes/frame_1.jpg\"}]}}");
  e = ReadRunFolder(overlay).status().message();
  EXPECT_NE(e.find("saliency_keyframes/frame_1.jpg"), std::string::npos) << e;
  fs::create_directories(overlay / "saliency_keyframes");
  Write(overlay / "saliency_keyframes/frame_1.jpg", "not a jpeg");
  e = ReadRunFolder(overlay).status().message();
  EXPECT_NE(e.find("frame_1.jpg: not a JPEG file"), std::string::npos) << e;
  Write(overlay / "saliency_keyframes/frame_1.jpg", std::string("\xFF\xD8\xFF\xE0", 4));
  Result<nlohmann::json> ok = ReadRunFolder(overlay);
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  EXPECT_EQ((*ok)["overlays"][0]["src"], "data:image/jpeg;base64,/9j/4A==");
  for (const fs::path& p : {dir, empty, good, overlay}) fs::remove_all(p);
}

TEST(Base64, MatchesRfc4648TestVectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
}

TEST(ComparisonRows, ThePapersColumnsAgainstTheFirstRun) {
  const fs::path base = MakeRun("base", 4.0, 26.0373, 0.02);
  const fs::path att = MakeRun("att", 3.0, 19.4524, 0.01);
  std::vector<nlohmann::json> runs = {*ReadRunFolder(base), *ReadRunFolder(att)};
  const nlohmann::json rows = ComparisonRows(runs);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_DOUBLE_EQ(rows[0]["mean_ms"].get<double>(), 4.0);  // total / frames
  EXPECT_DOUBLE_EQ(rows[0]["p_i"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(rows[1]["p_i"].get<double>(), 0.25);             // (4 - 3) / 4
  EXPECT_NEAR(rows[1]["gamma_log10"].get<double>(), 0.1266, 5e-5);  // the paper's MH01 entry
  EXPECT_NEAR(rows[1]["gamma_log2"].get<double>(), 0.4206, 5e-5);
  EXPECT_DOUBLE_EQ(rows[1]["ate_rmse_m"].get<double>(), 0.01);
  EXPECT_EQ(rows[1]["keyframes"], 2);
  fs::remove_all(base);
  fs::remove_all(att);
}

TEST(RenderReportHtml, IsSelfContainedAndAScriptTagInALabelCannotBreakIt) {
  const fs::path dir = MakeRun("page", 4.0, 20.0, 0.01);
  nlohmann::json run = *ReadRunFolder(dir);
  run["label"] = "evil </script><script>alert(1)</script>";
  const std::string html = RenderReportHtml({run}, "a <title>");
  EXPECT_NE(html.find("Content-Security-Policy"), std::string::npos);
  EXPECT_NE(html.find("<title>a &lt;title&gt;</title>"), std::string::npos);
  // Exactly the two script elements' ends: the data's "</" is escaped as "<\/".
  std::size_t ends = 0;
  for (std::size_t at = html.find("</script>"); at != std::string::npos; at = html.find("</script>", at + 1)) ++ends;
  EXPECT_EQ(ends, 2u);
  EXPECT_NE(html.find("evil <\\/script>"), std::string::npos);
  // Nothing is loaded from anywhere: no src= or href= attributes at all in the page's own markup.
  EXPECT_EQ(html.find(" src=\""), std::string::npos);
  EXPECT_EQ(html.find(" href=\""), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace attslam::report
