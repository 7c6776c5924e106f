// `attslam compare`: Attention-SLAM configurations beside the ORB-SLAM baseline, N runs each, as one table
// (runtime/eval/compare_table.h for the numbers, compare_report.h for the files).
//
// Every run is a child process of this same executable, `attslam run SEQ --out DIR/runs/<seq>/<config>/run<k> ...`
// (child_process.h), so a run that crashes or fails is recorded with its exit code and stderr and the rest go on.
// It is spawned as /proc/self/exe, the file this process was started from: rebuilding the binary during a long
// comparison cannot mix two builds in one table. Everything the command line names is checked before the first
// run starts, and the table files are written atomically once the runs are over, so a bad command line leaves no
// half-written table.
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numeric>
#include <sstream>
#include <system_error>
#include <utility>

#include "runtime/apps/child_process.h"
#include "runtime/apps/cli.h"
#include "runtime/apps/commands.h"
#include "runtime/apps/compare_plan.h"
#include "runtime/apps/model_files.h"
#include "runtime/eval/compare_report.h"
#include "runtime/io/text_file.h"
#include "runtime/report/html_report.h"
#include "runtime/report/run_folder.h"

namespace attslam::cli {

namespace {

namespace fs = std::filesystem;

constexpr int kExitInterrupted = 130;  // the shell's code for SIGINT

fs::path RunDir(const CompareOptions& o, const ComparePlan& plan, std::size_t sequence, std::size_t config, int run) {
  return o.out / "runs" / plan.table.sequences[sequence] / plan.config_dirs[config] / ("run" + std::to_string(run));
}

// One run: spawn, wait, read its stats.json. The record says what happened, whatever happened.
eval::RunRecord RunOne(const CompareOptions& o, const ComparePlan& plan, const eval::ScheduledRun& s) {
  eval::RunRecord r;
  r.sequence = s.sequence;
  r.config = s.config;
  r.run = s.run;
  const fs::path dir = RunDir(o, plan, s.sequence, s.config, s.run);
  std::error_code ec;
  fs::remove_all(dir, ec);  // a stats.json left by an earlier comparison must not stand in for this run's
  fs::create_directories(dir, ec);
  if (ec) {
    r.exit_code = -1;
    r.error = "cannot create " + dir.string() + ": " + ec.message();
    return r;
  }
  ChildCommand command;
  command.executable = "/proc/self/exe";
  command.args = RunArguments(o, plan.sequence_dirs[s.sequence], dir, plan.table.configs[s.config]);
  command.stdout_file = dir / "stdout.txt";
  command.stderr_file = dir / "stderr.txt";
  Result<ChildExit> exit = RunChild(command);
  if (!exit.ok()) {
    r.exit_code = -1;
    r.error = exit.status().message();
    return r;
  }
  r.exit_code = exit->exit_code;
  r.wall_s = exit->wall_s;
  if (!exit->ok()) {
    r.error = FileTail(command.stderr_file);
    if (exit->signal != 0)
      r.error += (r.error.empty() ? "" : "\n") + std::string("killed by signal ") + strsignal(exit->signal);
    return r;
  }
  const fs::path stats = dir / "stats.json";
  std::ifstream in(stats, std::ios::binary);
  std::stringstream content;
  content << in.rdbuf();
  Result<eval::RunMetrics> metrics = in ? eval::ParseRunStats(content.str(), stats.string())
                                        : Result<eval::RunMetrics>(Status::NotFound("no " + stats.string()));
  if (!metrics.ok()) {
    r.error = metrics.status().ToString();
    return r;
  }
  r.ok = true;
  r.metrics = *metrics;
  return r;
}

void PrintProgress(const eval::CompareTable& t, const eval::RunRecord& r, std::size_t done, std::size_t total) {
  const eval::CompareConfig& c = t.configs[r.config];
  std::fprintf(stderr, "attslam compare: [%zu/%zu] %s %s/%s run %d: ", done, total, t.sequences[r.sequence].c_str(),
               c.source.c_str(), c.entropy.c_str(), r.run);
  if (!r.ok) {
    const std::size_t newline = r.error.find_last_of('\n');
    std::fprintf(stderr, "FAILED (exit %d): %s\n", r.exit_code,
                 r.error.substr(newline == std::string::npos ? 0 : newline + 1).c_str());
    return;
  }
  if (r.metrics.ate_rmse_m) {
    std::fprintf(stderr, "ATE %.4f m, ", *r.metrics.ate_rmse_m);
  } else {
    std::fprintf(stderr, "no ATE, ");
  }
  std::fprintf(stderr, "%.2f ms/frame, %.1f s\n", r.metrics.mean_tracking_ms, r.wall_s);
}

// Ctrl-C and SIGTERM are blocked while the runs go on, and looked for between runs: the child (which gets its own
// SIGINT from the terminal) stops and writes its outputs, and the comparison then writes the table of the runs
// done so far instead of dying with nothing.
class DeferStopSignals {
 public:
  DeferStopSignals() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, &previous_);
  }
  ~DeferStopSignals() {
    // Take a pending signal here, so that restoring the mask does not deliver it and end the process.
    timespec zero{};
    while (sigtimedwait(&set_, nullptr, &zero) > 0) {
    }
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }
  DeferStopSignals(const DeferStopSignals&) = delete;
  DeferStopSignals& operator=(const DeferStopSignals&) = delete;

  bool pending() const {
    sigset_t p;
    sigpending(&p);
    return sigismember(&p, SIGINT) == 1 || sigismember(&p, SIGTERM) == 1;
  }

 private:
  sigset_t set_{}, previous_{};
};

std::string ReadCpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::stringstream s;
  s << in.rdbuf();
  return eval::CpuModelName(s.str());
}

// DIR/report_<sequence>.html (attslam report): run 0 of each configuration of the sequence that finished, the
// baseline (source none, entropy off first) first, so the page's P_i and gamma are against it.
Status WriteSequenceReport(const CompareOptions& o, const ComparePlan& plan, std::size_t sequence, fs::path* written) {
  const eval::CompareTable& table = plan.table;
  // none/off, then none with an entropy mode, then the rest, each in the table's order.
  const auto rank = [&](std::size_t c) {
    return table.configs[c].source != "none" ? 2 : table.configs[c].entropy != "off" ? 1 : 0;
  };
  std::vector<std::size_t> order(table.configs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return rank(a) < rank(b); });
  std::vector<nlohmann::json> runs;
  for (const std::size_t c : order) {
    const bool ok = std::any_of(table.runs.begin(), table.runs.end(), [&](const eval::RunRecord& r) {
      return r.sequence == sequence && r.config == c && r.run == 0 && r.ok;
    });
    if (!ok) continue;
    Result<nlohmann::json> run = report::ReadRunFolder(RunDir(o, plan, sequence, c, 0));
    if (!run.ok()) return run.status();
    (*run)["label"] = table.configs[c].source + " / entropy " + table.configs[c].entropy;
    runs.push_back(std::move(*run));
  }
  if (runs.empty()) return Status::Ok();
  *written = o.out / ("report_" + table.sequences[sequence] + ".html");
  return io::WriteFileAtomic(*written, report::RenderReportHtml(runs, "attslam compare: " + table.sequences[sequence]));
}

}  // namespace

CommandText CompareCommandText() {
  CommandText t;
  t.name = "compare";
  t.summary = "Attention-SLAM beside the ORB-SLAM baseline: N runs per configuration, one table";
  t.usage =
      "attslam compare SEQUENCE_DIR... --out DIR [--runs N] [--threads 1|2] [--sources none,salnavnet,...] "
      "[--entropy off,veto,...] [--saliency-floor B] [--model-dir DIR] [--max-frames N] [--config YAML]";
  t.description =
      "Runs `attslam run` on every sequence for every configuration (a --sources source with an --entropy mode),\n"
      "--runs times each, each run a child process writing to DIR/runs/<seq>/<source>_<entropy>/run<k>. Round k\n"
      "starts every sequence's configurations at configuration k, so drift of the machine hits them alike. Then\n"
      "writes DIR/compare.md, compare.csv and compare.json: per sequence and configuration the median of the runs\n"
      "(with min and max) of ATE RMSE and mean, mean tracking time and P_i = (T_base - T) / T_base, keyframes,\n"
      "beta and gamma = log(beta_base / beta) in log2 and log10, tracked ratio and resets, and the failed runs;\n"
      "the baseline is `none`/`off` of the same sequence (else `none` with the same entropy mode). The last rows\n"
      "average each configuration over the sequences, like the paper's tables. A failed run is recorded (exit code,\n"
      "stderr) and the others go on; the exit code is then 1. Ctrl-C stops after the current run and writes the\n"
      "table of the runs done (exit 130). Last, DIR/report_<seq>.html per sequence (attslam report): run 0 of\n"
      "each configuration side by side, the baseline first.";
  return t;
}

int RunCompare(const std::vector<std::string>& argv) {
  const CommandText text = CompareCommandText();
  CLI::App app;
  SetUpCommand(app, text);
  CompareOptions o;
  double floor = 0;
  app.add_option("SEQUENCE_DIR", o.sequences, "EuRoC ASL or TUM RGB-D folders")->required()->type_name("");
  app.add_option("--out", o.out, "folder for the table and the runs (created)")->required()->type_name("DIR");
  app.add_option("--runs", o.runs, "runs per configuration")
      ->type_name("N")
      ->check(ExpectInteger())
      ->capture_default_str();
  app.add_option("--threads", o.threads, "attslam run --threads: 1 synchronous, 2 tracking and mapping threads")
      ->type_name("N")
      ->check(ExpectInteger())
      ->capture_default_str();
  app.add_option("--sources", o.sources,
                 "saliency sources, comma separated: none (the baseline), salnavnet, salnavnet-f32, centre, spectral, "
                 "maps:DIR")
      ->type_name("LIST")
      ->capture_default_str();
  app.add_option("--entropy", o.entropy, "entropy keyframe modes, comma separated: off, veto, trigger, both")
      ->type_name("LIST")
      ->capture_default_str();
  app.add_option("--saliency-floor", floor, "attslam run --saliency-floor (b in w = (p + b) / 255)")
      ->type_name("B")
      ->check(ExpectNumber());
  app.add_option("--model-dir", o.model_dir, "folder of salnavnet_lite_{int8,f32}.safetensors")->type_name("DIR");
  app.add_option("--max-frames", o.max_frames, "stop every run after N frames")->type_name("N")->check(ExpectInteger());
  app.add_option("--config", o.settings, "ORB-SLAM2 settings file for every run (the intrinsics of a TUM folder)")
      ->type_name("YAML");
  if (const std::optional<int> exit_code = ParseCommandLine(app, text, argv)) return *exit_code;
  if (app.count("--saliency-floor") > 0) o.floor = floor;
  o.pass_model_dir = !o.model_dir.empty();
  if (!o.pass_model_dir) o.model_dir = DefaultModelDir();  // each run finds the same folder itself

  Result<ComparePlan> plan = MakeComparePlan(o);
  if (!plan.ok()) {
    PrintError("compare", plan.status());
    return plan.status().code() == StatusCode::kInvalidArgument ? kExitUsage : kExitFailure;
  }
  eval::CompareTable& table = plan->table;
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    PrintError("compare", Status::IoError("cannot create " + o.out.string() + ": " + ec.message()));
    return kExitFailure;
  }

  const std::vector<eval::ScheduledRun> schedule =
      eval::CompareSchedule(table.sequences.size(), table.configs.size(), o.runs);
  bool interrupted = false;
  {
    DeferStopSignals defer;
    for (const eval::ScheduledRun& s : schedule) {
      table.runs.push_back(RunOne(o, *plan, s));
      PrintProgress(table, table.runs.back(), table.runs.size(), schedule.size());
      if (defer.pending() || table.runs.back().exit_code == kExitInterrupted) {
        std::fprintf(stderr, "attslam compare: interrupted; writing the table of the %zu runs done\n",
                     table.runs.size());
        interrupted = true;
        break;
      }
    }
  }
  eval::BuildCompareRows(table);

  eval::CompareHeader header;
  header.version = ATTSLAM_VERSION;
  header.cpu_model = ReadCpuModel();
  header.threads = o.threads;
  header.runs = o.runs;
  header.max_frames = o.max_frames;
  header.saliency_floor = o.floor;
  const std::string md = eval::CompareMarkdown(header, table);
  for (const auto& [name, content] : {std::pair<const char*, std::string>{"compare.md", md},
                                      {"compare.csv", eval::CompareCsv(table)},
                                      {"compare.json", eval::CompareJson(header, table)}}) {
    if (Status st = io::WriteFileAtomic(o.out / name, content); !st.ok()) {
      PrintError("compare", st);
      return kExitFailure;
    }
  }
  std::fputs(md.c_str(), stdout);
  for (std::size_t q = 0; q < table.sequences.size(); ++q) {
    fs::path page;
    if (Status st = WriteSequenceReport(o, *plan, q, &page); !st.ok()) {
      PrintError("compare", st.WithContext("the report of " + table.sequences[q]));
      return kExitFailure;
    }
    if (!page.empty()) std::fprintf(stderr, "attslam compare: wrote %s\n", page.string().c_str());
  }
  std::size_t failed = 0;
  for (const eval::RunRecord& r : table.runs) failed += r.ok ? 0 : 1;
  if (interrupted) return kExitInterrupted;
  if (failed > 0) {
    std::fprintf(stderr, "attslam compare: %zu of %zu runs failed; see 'Failed runs' in %s\n", failed,
                 table.runs.size(), (o.out / "compare.md").string().c_str());
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace attslam::cli
