#include "runtime/eval/saliency_eval.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

namespace attslam::eval {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> SplitCsvLine(std::string line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF files (Python's csv module writes them)
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

Result<cv::Mat> ReadImage(const fs::path& path, int flags, const std::string& what) {
  cv::Mat m = cv::imread(path.string(), flags);
  if (m.empty()) return Status::ParseError(path.string() + ": cannot read the " + what + " image");
  return m;
}

struct Accumulator {
  SaliencyEvalRow row;
  double cc = 0, kl = 0, sim = 0, nss = 0, auc = 0, ms = 0;
  void Finish() {
    const double n = row.images, nf = row.images_with_fixations;
    row.mean.cc = cc / n, row.mean.kl = kl / n, row.mean.sim = sim / n, row.ms_per_image = ms / n;
    row.mean.nss = nf > 0 ? nss / nf : 0.0;
    row.mean.auc_judd = nf > 0 ? auc / nf : 0.0;
  }
};

}  // namespace

Result<std::vector<SaliencySample>> ReadSaliencySplit(const fs::path& split_csv, const fs::path& data_root,
                                                      const std::string& which) {
  std::ifstream in(split_csv);
  if (!in) return Status::NotFound(split_csv.string() + ": cannot open the split file");
  std::string line;
  if (!std::getline(in, line)) return Status::ParseError(split_csv.string() + ": empty file, expected a header");
  const std::vector<std::string> header = SplitCsvLine(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* name : {"dataset", "image", "map", "fixations", "split"}) {
    if (!col.count(name)) {
      return Status::ParseError(split_csv.string() + ":1: missing column '" + name +
                                "' (expected dataset,image,map,fixations,split)");
    }
  }
  std::vector<SaliencySample> out;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = SplitCsvLine(line);
    const std::string where = split_csv.string() + ":" + std::to_string(line_no);
    if (cells.size() != header.size()) {
      return Status::ParseError(where + ": expected " + std::to_string(header.size()) + " fields, found " +
                                std::to_string(cells.size()));
    }
    const std::string& split = cells[col["split"]];
    if (split != "train" && split != "tune" && split != "val") {
      return Status::ParseError(where + ": split must be train, tune or val, found '" + split + "'");
    }
    if (split != which) continue;
    SaliencySample s;
    s.dataset = cells[col["dataset"]];
    const fs::path base = data_root / s.dataset;
    s.image = base / cells[col["image"]];
    s.density = base / cells[col["map"]];
    if (!cells[col["fixations"]].empty()) s.fixations = base / cells[col["fixations"]];
    for (const fs::path* p : {&s.image, &s.density, &s.fixations}) {
      if (!p->empty() && !fs::exists(*p)) return Status::NotFound(where + ": " + p->string() + " does not exist");
    }
    out.push_back(std::move(s));
  }
  if (out.empty()) return Status::NotFound(split_csv.string() + ": no rows with split '" + which + "'");
  return out;
}

Result<std::vector<SaliencyEvalRow>> EvaluateSaliency(saliency::SaliencySource& source,
                                                      const std::vector<SaliencySample>& samples) {
  std::vector<Accumulator> acc;  // per dataset, in order of appearance
  Accumulator all;
  all.row.source = source.name(), all.row.dataset = "all";
  cv::Mat map;
  for (const SaliencySample& s : samples) {
    ATTSLAM_ASSIGN_OR_RETURN(cv::Mat image, ReadImage(s.image, cv::IMREAD_COLOR, "stimulus"));
    ATTSLAM_ASSIGN_OR_RETURN(cv::Mat density, ReadImage(s.density, cv::IMREAD_GRAYSCALE, "density"));
    if (density.size() != image.size()) {
      return Status::InvalidArgument(s.density.string() + ": density map is " + std::to_string(density.cols) + "x" +
                                     std::to_string(density.rows) + ", its image " + s.image.string() + " is " +
                                     std::to_string(image.cols) + "x" + std::to_string(image.rows));
    }
    source.Reset();
    const auto t0 = std::chrono::steady_clock::now();
    ATTSLAM_RETURN_IF_ERROR(source.Predict(image, map));
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    auto context = [&](const char* metric) { return std::string(metric) + " of " + s.image.string(); };
    Result<double> cc = CorrelationCoefficient(map, density);
    if (!cc.ok()) return cc.status().WithContext(context("CC"));
    Result<double> kl = KlDivergence(map, density);
    if (!kl.ok()) return kl.status().WithContext(context("KL"));
    Result<double> sim = Similarity(map, density);
    if (!sim.ok()) return sim.status().WithContext(context("SIM"));

    auto it = std::find_if(acc.begin(), acc.end(), [&](const Accumulator& a) { return a.row.dataset == s.dataset; });
    if (it == acc.end()) {
      acc.emplace_back();
      acc.back().row.source = source.name(), acc.back().row.dataset = s.dataset;
      it = acc.end() - 1;
    }
    for (Accumulator* a : {&*it, &all}) {
      a->row.images += 1;
      a->cc += *cc, a->kl += *kl, a->sim += *sim, a->ms += ms;
    }
    if (!s.fixations.empty()) {
      ATTSLAM_ASSIGN_OR_RETURN(cv::Mat fix, ReadImage(s.fixations, cv::IMREAD_GRAYSCALE, "fixation"));
      Result<double> nss = NormalizedScanpathSaliency(map, fix);
      if (!nss.ok()) return nss.status().WithContext(context("NSS"));
      Result<double> auc = AucJudd(map, fix);
      if (!auc.ok()) return auc.status().WithContext(context("AUC-Judd"));
      for (Accumulator* a : {&*it, &all}) {
        a->row.images_with_fixations += 1;
        a->nss += *nss, a->auc += *auc;
      }
    }
  }
  std::vector<SaliencyEvalRow> rows;
  for (Accumulator& a : acc) a.Finish(), rows.push_back(a.row);
  if (acc.size() > 1) all.Finish(), rows.push_back(all.row);
  return rows;
}

}  // namespace attslam::eval
