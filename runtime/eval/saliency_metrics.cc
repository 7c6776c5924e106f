#include "runtime/eval/saliency_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <string_view>
#include <vector>

namespace attslam::eval {
namespace {

// MATLAB's eps, the constant of the benchmark's KLdiv.m.
constexpr double kEps = std::numeric_limits<double>::epsilon();

std::string SizeString(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

std::string TypeString(int type) {
  const int depth = CV_MAT_DEPTH(type);
  const char* d = depth == CV_8U    ? "8U"
                  : depth == CV_8S  ? "8S"
                  : depth == CV_16U ? "16U"
                  : depth == CV_16S ? "16S"
                  : depth == CV_32S ? "32S"
                  : depth == CV_32F ? "32F"
                  : depth == CV_64F ? "64F"
                                    : "16F";
  return std::string("CV_") + d + "C" + std::to_string(CV_MAT_CN(type));
}

// A continuous CV_64F copy of a map, or why the map cannot be used.
Result<cv::Mat> ToDouble(const cv::Mat& m, std::string_view name) {
  if (m.empty()) return Status::InvalidArgument(std::string(name) + " map is empty");
  const int depth = m.depth();
  if (m.channels() != 1 || (depth != CV_8U && depth != CV_32F && depth != CV_64F)) {
    return Status::InvalidArgument(std::string(name) + " map must be single-channel CV_8U, CV_32F or CV_64F, found " +
                                   TypeString(m.type()));
  }
  cv::Mat d;
  m.convertTo(d, CV_64F);  // a fresh, continuous buffer
  if (!cv::checkRange(d)) return Status::InvalidArgument(std::string(name) + " map has a NaN or infinite value");
  return d;
}

struct MapPair {
  cv::Mat a, b;
};

Result<MapPair> Prepare(const cv::Mat& a, std::string_view a_name, const cv::Mat& b, std::string_view b_name) {
  MapPair p;
  { ATTSLAM_ASSIGN_OR_RETURN(p.a, ToDouble(a, a_name)); }
  { ATTSLAM_ASSIGN_OR_RETURN(p.b, ToDouble(b, b_name)); }
  if (p.a.size() != p.b.size()) {
    return Status::InvalidArgument(std::string(a_name) + " map is " + SizeString(p.a) + " but " + std::string(b_name) +
                                   " map is " + SizeString(p.b) + " (width x height); the sizes must match");
  }
  return p;
}

const double* Begin(const cv::Mat& m) {
  return m.ptr<double>(0);
}
const double* End(const cv::Mat& m) {
  return m.ptr<double>(0) + m.total();
}

double Mean(const cv::Mat& m) {
  return std::accumulate(Begin(m), End(m), 0.0) / static_cast<double>(m.total());
}

Status RequireNonConstant(const cv::Mat& m, std::string_view name, std::string_view metric) {
  const auto [lo, hi] = std::minmax_element(Begin(m), End(m));
  if (*lo == *hi) {
    return Status::InvalidArgument(std::string(name) + " map is constant (every pixel " + std::to_string(*lo) + "); " +
                                   std::string(metric) + " needs a map that varies");
  }
  return Status::Ok();
}

// s / sum s after checking that s is a distribution (non-negative, not all zero).
Status NormaliseToSumOne(cv::Mat& m, std::string_view name, std::string_view metric) {
  const double lo = *std::min_element(Begin(m), End(m));
  if (lo < 0) {
    return Status::InvalidArgument(std::string(name) + " map has a negative value (" + std::to_string(lo) + "); " +
                                   std::string(metric) + " needs a non-negative map");
  }
  const double sum = std::accumulate(Begin(m), End(m), 0.0);
  if (!(sum > 0)) {
    return Status::InvalidArgument(std::string(name) + " map is all zero; " + std::string(metric) +
                                   " needs a map with positive mass");
  }
  m /= sum;
  return Status::Ok();
}

// splitmix64: a fixed, well-mixed order for tied saliency values.
std::uint64_t TieKey(std::uint64_t index) {
  constexpr std::uint64_t kSeed = 0x5a11e2c0ffee1234ULL;
  std::uint64_t z = kSeed + (index + 1) * 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

Result<double> CorrelationCoefficient(const cv::Mat& saliency, const cv::Mat& density) {
  MapPair p;
  { ATTSLAM_ASSIGN_OR_RETURN(p, Prepare(saliency, "saliency", density, "density")); }
  ATTSLAM_RETURN_IF_ERROR(RequireNonConstant(p.a, "saliency", "CC"));
  ATTSLAM_RETURN_IF_ERROR(RequireNonConstant(p.b, "density", "CC"));
  const double ma = Mean(p.a), mb = Mean(p.b);
  const double* a = Begin(p.a);
  const double* b = Begin(p.b);
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < p.a.total(); ++i) {
    const double da = a[i] - ma, db = b[i] - mb;
    sab += da * db;
    saa += da * da;
    sbb += db * db;
  }
  return sab / std::sqrt(saa * sbb);
}

Result<double> NormalizedScanpathSaliency(const cv::Mat& saliency, const cv::Mat& fixations) {
  MapPair p;
  { ATTSLAM_ASSIGN_OR_RETURN(p, Prepare(saliency, "saliency", fixations, "fixation")); }
  ATTSLAM_RETURN_IF_ERROR(RequireNonConstant(p.a, "saliency", "NSS"));
  const std::size_t n = p.a.total();
  const double mean = Mean(p.a);
  const double* s = Begin(p.a);
  const double* f = Begin(p.b);
  double ss = 0, sum_fixated = 0;
  std::size_t n_fixated = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = s[i] - mean;
    ss += d * d;
    if (f[i] != 0) {
      sum_fixated += d;
      ++n_fixated;
    }
  }
  if (n_fixated == 0) return Status::InvalidArgument("fixation map has no fixated (non-zero) pixel; NSS needs one");
  const double std_dev = std::sqrt(ss / static_cast<double>(n - 1));  // n >= 2: a constant map was rejected
  return sum_fixated / static_cast<double>(n_fixated) / std_dev;
}

Result<double> KlDivergence(const cv::Mat& saliency, const cv::Mat& density) {
  MapPair p;
  { ATTSLAM_ASSIGN_OR_RETURN(p, Prepare(saliency, "saliency", density, "density")); }
  ATTSLAM_RETURN_IF_ERROR(NormaliseToSumOne(p.a, "saliency", "KL"));
  ATTSLAM_RETURN_IF_ERROR(NormaliseToSumOne(p.b, "density", "KL"));
  const double* s = Begin(p.a);
  const double* g = Begin(p.b);
  double kl = 0;
  for (std::size_t i = 0; i < p.a.total(); ++i) kl += g[i] * std::log(kEps + g[i] / (s[i] + kEps));
  return kl;
}

Result<double> Similarity(const cv::Mat& saliency, const cv::Mat& density) {
  MapPair p;
  { ATTSLAM_ASSIGN_OR_RETURN(p, Prepare(saliency, "saliency", density, "density")); }
  // similarity.m: each map to [0, 1] by its range, then to sum 1.
  for (auto [m, name] : {std::pair<cv::Mat*, const char*>{&p.a, "saliency"}, {&p.b, "density"}}) {
    ATTSLAM_RETURN_IF_ERROR(RequireNonConstant(*m, name, "SIM"));
    const auto [lo, hi] = std::minmax_element(Begin(*m), End(*m));
    const double lo_v = *lo, range = *hi - *lo;
    double* v = m->ptr<double>(0);
    double sum = 0;
    for (std::size_t i = 0; i < m->total(); ++i) {
      v[i] = (v[i] - lo_v) / range;  // >= 0 exactly: x >= lo rounds to a non-negative difference
      sum += v[i];
    }
    *m /= sum;  // sum >= 1: the maximum maps to 1
  }
  const double* s = Begin(p.a);
  const double* g = Begin(p.b);
  double sim = 0;
  for (std::size_t i = 0; i < p.a.total(); ++i) sim += std::min(s[i], g[i]);
  return sim;
}

Result<double> AucJudd(const cv::Mat& saliency, const cv::Mat& fixations) {
  MapPair p;
  { ATTSLAM_ASSIGN_OR_RETURN(p, Prepare(saliency, "saliency", fixations, "fixation")); }
  ATTSLAM_RETURN_IF_ERROR(RequireNonConstant(p.a, "saliency", "AUC-Judd"));
  const std::size_t n = p.a.total();
  const double* s = Begin(p.a);
  const double* f = Begin(p.b);
  const std::size_t n_fixated = static_cast<std::size_t>(std::count_if(f, f + n, [](double v) { return v != 0; }));
  if (n_fixated == 0)
    return Status::InvalidArgument("fixation map has no fixated (non-zero) pixel; AUC-Judd needs one");
  if (n_fixated == n) {
    return Status::InvalidArgument("fixation map fixates every pixel; AUC-Judd needs at least one non-fixated pixel");
  }

  // Descending saliency; ties by the fixed hash (the infinitesimal-jitter order, see the header).
  struct Entry {
    double value;
    std::uint64_t key;
    bool fixated;
  };
  std::vector<Entry> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = {s[i], TieKey(i), f[i] != 0};
  std::sort(order.begin(), order.end(),
            [](const Entry& x, const Entry& y) { return x.value != y.value ? x.value > y.value : x.key > y.key; });

  // Walk down the ranking: at the i-th fixated pixel TP = i / Nf, FP = (non-fixated seen) / (Npix - Nf).
  const double nf = static_cast<double>(n_fixated), nn = static_cast<double>(n - n_fixated);
  double area = 0, prev_tp = 0, prev_fp = 0;
  std::size_t fixated_seen = 0, others_seen = 0;
  for (const Entry& e : order) {
    if (!e.fixated) {
      ++others_seen;
      continue;
    }
    ++fixated_seen;
    const double tp = static_cast<double>(fixated_seen) / nf;
    const double fp = static_cast<double>(others_seen) / nn;
    area += (fp - prev_fp) * (tp + prev_tp) / 2;
    prev_tp = tp;
    prev_fp = fp;
  }
  area += (1 - prev_fp) * (1 + prev_tp) / 2;  // to (1, 1)
  return area;
}

Result<SaliencyScores> ScoreSaliency(const cv::Mat& saliency, const cv::Mat& density, const cv::Mat& fixations) {
  SaliencyScores r;
  const auto run = [](Result<double> m, std::string_view name, double& out) -> Status {
    if (!m.ok()) return m.status().WithContext(name);
    out = *m;
    return Status::Ok();
  };
  ATTSLAM_RETURN_IF_ERROR(run(CorrelationCoefficient(saliency, density), "CC", r.cc));
  ATTSLAM_RETURN_IF_ERROR(run(NormalizedScanpathSaliency(saliency, fixations), "NSS", r.nss));
  ATTSLAM_RETURN_IF_ERROR(run(KlDivergence(saliency, density), "KL", r.kl));
  ATTSLAM_RETURN_IF_ERROR(run(Similarity(saliency, density), "SIM", r.sim));
  ATTSLAM_RETURN_IF_ERROR(run(AucJudd(saliency, fixations), "AUC-Judd", r.auc_judd));
  return r;
}

}  // namespace attslam::eval
