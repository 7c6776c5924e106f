#include "runtime/frontend/orb_profile.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <string>
#include <utility>

#include "runtime/frontend/orb_adapter.h"
#include "runtime/io/image.h"

namespace attslam::frontend {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

void CountKeypoints(const std::vector<int>& counts, OrbProfile* p) {
  if (counts.empty()) return;
  double sum = 0;
  for (int c : counts) sum += c;
  p->keypoints_mean = sum / static_cast<double>(counts.size());
  p->keypoints_min = *std::min_element(counts.begin(), counts.end());
  p->keypoints_max = *std::max_element(counts.begin(), counts.end());
}

}  // namespace

Result<std::vector<cv::Mat>> LoadImageFolder(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return Status::NotFound(dir.string() + ": not a folder");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg")) files.push_back(e.path());
  }
  if (ec) return Status::IoError(dir.string() + ": " + ec.message());
  if (files.empty()) return Status::NotFound(dir.string() + ": no .png or .jpg images in this folder");
  std::sort(files.begin(), files.end());
  std::vector<cv::Mat> frames;
  frames.reserve(files.size());
  for (const auto& f : files) {
    Result<cv::Mat> im = io::LoadGrayImage(f);
    if (!im.ok()) return im.status();
    frames.push_back(std::move(*im));
  }
  return frames;
}

TimingStats Summarize(std::vector<double> s) {
  TimingStats t;
  if (s.empty()) return t;
  std::sort(s.begin(), s.end());
  double sum = 0;
  for (double v : s) sum += v;
  t.mean_ms = sum / static_cast<double>(s.size());
  const std::size_t n = s.size();
  t.median_ms = n % 2 == 1 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
  t.min_ms = s.front();
  t.max_ms = s.back();
  return t;
}

namespace {

// Samples of one extractor, turned into an OrbProfile at the end.
struct OursSamples {
  std::vector<double> total, pyr, fast, dist, orient, blur, desc;
  std::vector<int> counts;
  std::vector<double> per_level;

  void Add(const kernels::orb::OrbFeatures& f, double ms) {
    total.push_back(ms);
    pyr.push_back(f.timings.pyramid_ms);
    fast.push_back(f.timings.fast_ms);
    dist.push_back(f.timings.distribute_ms);
    orient.push_back(f.timings.orient_ms);
    blur.push_back(f.timings.blur_ms);
    desc.push_back(f.timings.describe_ms);
    counts.push_back(static_cast<int>(f.size()));
    for (const auto& kp : f.keypoints) per_level[static_cast<std::size_t>(kp.level)] += 1.0;
  }
  OrbProfile Finish(std::string name) const {
    OrbProfile p;
    p.name = std::move(name);
    p.frames = static_cast<int>(total.size());
    p.keypoints_per_level = per_level;
    for (double& c : p.keypoints_per_level) c /= std::max(1, p.frames);
    p.total = Summarize(total);
    p.pyramid = Summarize(pyr);
    p.fast = Summarize(fast);
    p.distribute = Summarize(dist);
    p.orient = Summarize(orient);
    p.blur = Summarize(blur);
    p.describe = Summarize(desc);
    CountKeypoints(counts, &p);
    return p;
  }
};

struct OpenCvSamples {
  std::vector<double> total;
  std::vector<int> counts;
  std::vector<double> per_level;

  void Add(const std::vector<cv::KeyPoint>& kps, double ms) {
    total.push_back(ms);
    counts.push_back(static_cast<int>(kps.size()));
    for (const auto& kp : kps) {
      if (kp.octave >= 0 && static_cast<std::size_t>(kp.octave) < per_level.size())
        per_level[static_cast<std::size_t>(kp.octave)] += 1.0;
    }
  }
  OrbProfile Finish() const {
    OrbProfile p;
    p.name = "cv::ORB";
    p.frames = static_cast<int>(total.size());
    p.keypoints_per_level = per_level;
    for (double& c : p.keypoints_per_level) c /= std::max(1, p.frames);
    p.total = Summarize(total);
    CountKeypoints(counts, &p);
    return p;
  }
};

std::string OursName(const kernels::orb::OrbExtractor& extractor) {
  return std::string("attslam ") + std::string(kernels::IsaName(extractor.isa()));
}

}  // namespace

Result<OrbProfile> ProfileOrb(kernels::orb::OrbExtractor& extractor, const std::vector<cv::Mat>& frames, int repeat) {
  kernels::orb::OrbFeatures f;
  for (const cv::Mat& im : frames) ATTSLAM_RETURN_IF_ERROR(ExtractOrb(extractor, im, &f));  // warm-up
  OursSamples s;
  s.per_level.assign(static_cast<std::size_t>(extractor.options().levels), 0.0);
  for (int r = 0; r < repeat; ++r) {
    for (const cv::Mat& im : frames) {
      const auto t0 = Clock::now();
      ATTSLAM_RETURN_IF_ERROR(ExtractOrb(extractor, im, &f));
      s.Add(f, Ms(t0, Clock::now()));
    }
  }
  return s.Finish(OursName(extractor));
}

Result<OrbComparison> ProfileOrbAgainstOpenCv(kernels::orb::OrbExtractor& extractor, const std::vector<cv::Mat>& frames,
                                              int repeat) {
  OrbComparison c;
  try {
    cv::Ptr<cv::ORB> orb = MakeOpenCvOrb(extractor.options());
    kernels::orb::OrbFeatures f;
    std::vector<cv::KeyPoint> kps;
    cv::Mat desc;
    for (const cv::Mat& im : frames) {  // warm-up
      ATTSLAM_RETURN_IF_ERROR(ExtractOrb(extractor, im, &f));
      orb->detectAndCompute(im, cv::noArray(), kps, desc);
    }
    const std::size_t levels = static_cast<std::size_t>(extractor.options().levels);
    OursSamples ours;
    OpenCvSamples theirs;
    ours.per_level.assign(levels, 0.0);
    theirs.per_level.assign(levels, 0.0);
    for (int r = 0; r < repeat; ++r) {
      std::vector<double> ours_pass, theirs_pass;
      for (const cv::Mat& im : frames) {
        auto t0 = Clock::now();
        ATTSLAM_RETURN_IF_ERROR(ExtractOrb(extractor, im, &f));
        const double ours_ms = Ms(t0, Clock::now());
        t0 = Clock::now();
        orb->detectAndCompute(im, cv::noArray(), kps, desc);
        const double theirs_ms = Ms(t0, Clock::now());
        ours.Add(f, ours_ms);
        theirs.Add(kps, theirs_ms);
        ours_pass.push_back(ours_ms);
        theirs_pass.push_back(theirs_ms);
      }
      c.pass_ratios.push_back(Summarize(ours_pass).median_ms / Summarize(theirs_pass).median_ms);
    }
    c.ours = ours.Finish(OursName(extractor));
    c.theirs = theirs.Finish();
    c.median_pass_ratio = Summarize(c.pass_ratios).median_ms;
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("cv::ORB failed: ") + e.what());
  }
  return c;
}

cv::Ptr<cv::ORB> MakeOpenCvOrb(const kernels::orb::OrbExtractorOptions& o) {
  return cv::ORB::create(o.features, o.scale_factor, o.levels, /*edgeThreshold=*/31, /*firstLevel=*/0, /*WTA_K=*/2,
                         cv::ORB::HARRIS_SCORE, o.patch_size, o.ini_fast);
}

Result<OrbProfile> ProfileOpenCvOrb(const kernels::orb::OrbExtractorOptions& options,
                                    const std::vector<cv::Mat>& frames, int repeat) {
  try {
    cv::Ptr<cv::ORB> orb = MakeOpenCvOrb(options);
    std::vector<cv::KeyPoint> kps;
    cv::Mat desc;
    for (const cv::Mat& im : frames) orb->detectAndCompute(im, cv::noArray(), kps, desc);  // warm-up
    OpenCvSamples s;
    s.per_level.assign(static_cast<std::size_t>(options.levels), 0.0);
    for (int r = 0; r < repeat; ++r) {
      for (const cv::Mat& im : frames) {
        const auto t0 = Clock::now();
        orb->detectAndCompute(im, cv::noArray(), kps, desc);
        s.Add(kps, Ms(t0, Clock::now()));
      }
    }
    return s.Finish();
  } catch (const cv::Exception& e) {
    return Status::Internal(std::string("cv::ORB failed: ") + e.what());
  }
}

}  // namespace attslam::frontend
