#include "kernels/orb/orb_extractor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>

#include "kernels/orb/orb_level.h"

namespace attslam::kernels::orb {
namespace {

using Clock = std::chrono::steady_clock;

Status OutOfRange(const char* field, const std::string& expected, const std::string& found) {
  return Status::InvalidArgument(std::string("OrbExtractorOptions.") + field + ": expected " + expected + ", found " +
                                 found);
}

}  // namespace

Status OrbExtractorOptions::Validate() const {
  if (features < 1 || features > 1000000) return OutOfRange("features", "1..1000000", std::to_string(features));
  if (!std::isfinite(scale_factor) || scale_factor <= 1.0f || scale_factor > 2.0f) {
    return OutOfRange("scale_factor", "a value in (1, 2]", std::to_string(scale_factor));
  }
  if (levels < 1 || levels > 16) return OutOfRange("levels", "1..16", std::to_string(levels));
  if (ini_fast < 1 || ini_fast > 254) return OutOfRange("ini_fast", "1..254", std::to_string(ini_fast));
  if (min_fast < 1 || min_fast > ini_fast) {
    return OutOfRange("min_fast", "1..ini_fast (" + std::to_string(ini_fast) + ")", std::to_string(min_fast));
  }
  if (edge_threshold < 19 || edge_threshold > 128) {
    return OutOfRange("edge_threshold", "19..128 (19 keeps the rotated pattern and the smoothing inside the level)",
                      std::to_string(edge_threshold));
  }
  if (patch_size != kPatchSize) {
    return OutOfRange("patch_size", "31 (the ORB test pattern is defined for 31x31)", std::to_string(patch_size));
  }
  if (cell_size < 8 || cell_size > 512) return OutOfRange("cell_size", "8..512", std::to_string(cell_size));
  if (!std::isfinite(regions_per_feature) || regions_per_feature < 1.0f || regions_per_feature > 8.0f) {
    return OutOfRange("regions_per_feature", "a value in [1, 8]", std::to_string(regions_per_feature));
  }
  return Status::Ok();
}

Status ValidateOrbImage(const ImageView& image, const OrbExtractorOptions& options) {
  if (image.data == nullptr) return Status::InvalidArgument("image: no pixel data (null pointer)");
  const int min_size = 2 * options.edge_threshold + 1;
  const std::string size = std::to_string(image.width) + "x" + std::to_string(image.height);
  if (image.width < min_size || image.height < min_size) {
    return Status::InvalidArgument("image is " + size + " pixels, smaller than the patch border: ORB needs at least " +
                                   std::to_string(min_size) + "x" + std::to_string(min_size) +
                                   " (2 * edge_threshold + 1, edge_threshold " +
                                   std::to_string(options.edge_threshold) + ")");
  }
  if (image.width > 65535 || image.height > 65535) {
    return Status::InvalidArgument("image is " + size + " pixels: at most 65535 in each direction is supported");
  }
  if (image.stride < image.width) {
    return Status::InvalidArgument("image: stride " + std::to_string(image.stride) + " bytes is below the width " +
                                   std::to_string(image.width) + " of an 8-bit single-channel image");
  }
  return Status::Ok();
}

std::vector<int> OrbFeaturesPerLevel(int features, float scale_factor, int levels) {
  if (levels < 1) return {};
  std::vector<int> n(static_cast<std::size_t>(levels), 0);
  const float factor = 1.0f / scale_factor;
  float per_level = static_cast<float>(features) * (1.0f - factor) /
                    (1.0f - static_cast<float>(std::pow(static_cast<double>(factor), static_cast<double>(levels))));
  int sum = 0;
  for (int l = 0; l + 1 < levels; ++l) {
    n[static_cast<std::size_t>(l)] = static_cast<int>(std::lround(per_level));
    sum += n[static_cast<std::size_t>(l)];
    per_level *= factor;
  }
  n[static_cast<std::size_t>(levels - 1)] = std::max(features - sum, 0);
  return n;
}

struct OrbExtractor::Impl {
  OrbExtractorOptions options;
  OrbKernels kernels;
  int width = 0, height = 0;
  std::vector<OrbLevel> levels;
  std::vector<int> own_levels, worker_levels;  // the split for two threads
  LevelScratch own_scratch, worker_scratch;

  // Worker for the two-thread option: processes worker_levels whenever `generation` moves on.
  std::thread worker;
  std::mutex mutex;
  std::condition_variable wake, done;
  long long generation = 0, finished = 0;
  bool stop = false;

  void Prepare(int w, int h);
  void RunLevels(const std::vector<int>& ids, LevelScratch* scratch) {
    for (int id : ids) ProcessLevel(kernels, options, scratch, &levels[static_cast<std::size_t>(id)]);
  }
  void WorkerLoop() {
    long long seen = 0;
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      wake.wait(lock, [&] { return stop || generation != seen; });
      if (stop) return;
      seen = generation;
      lock.unlock();
      RunLevels(worker_levels, &worker_scratch);
      lock.lock();
      finished = seen;
      done.notify_one();
    }
  }
};

void OrbExtractor::Impl::Prepare(int w, int h) {
  width = w;
  height = h;
  const std::vector<int> budget = OrbFeaturesPerLevel(options.features, options.scale_factor, options.levels);
  levels.clear();
  levels.resize(static_cast<std::size_t>(options.levels));
  const int min_size = 2 * options.edge_threshold + 1;
  float scale = 1.0f;
  for (int l = 0; l < options.levels; ++l) {
    OrbLevel& L = levels[static_cast<std::size_t>(l)];
    if (l > 0) scale *= options.scale_factor;  // the cumulative float product, as ORB-SLAM
    const float inv = 1.0f / scale;
    L.info.scale = scale;
    L.info.width = static_cast<int>(std::lrint(static_cast<float>(w) * inv));
    L.info.height = static_cast<int>(std::lrint(static_cast<float>(h) * inv));
    L.info.budget = budget[static_cast<std::size_t>(l)];
    L.info.used = L.info.width >= min_size && L.info.height >= min_size;
    if (!L.info.used) {  // smaller levels follow: none of them is built
      for (int m = l; m < options.levels; ++m) {
        levels[static_cast<std::size_t>(m)].info = L.info;
        levels[static_cast<std::size_t>(m)].info.used = false;
      }
      break;
    }
    AllocateLevel(options, l > 0 ? &levels[static_cast<std::size_t>(l - 1)] : nullptr, &L);
  }
  // Two threads: greedy split by area, largest level first, so both finish at about the same time.
  own_levels.clear();
  worker_levels.clear();
  double own = 0, other = 0;
  for (int l = 0; l < options.levels; ++l) {
    const OrbLevelInfo& info = levels[static_cast<std::size_t>(l)].info;
    if (!info.used) continue;
    const double area = static_cast<double>(info.width) * info.height;
    if (!options.two_threads || own <= other) {
      own_levels.push_back(l);
      own += area;
    } else {
      worker_levels.push_back(l);
      other += area;
    }
  }
  AllocateScratch(w, h, &own_scratch);
  if (!worker_levels.empty()) {
    const OrbLevelInfo& largest = levels[static_cast<std::size_t>(worker_levels.front())].info;
    AllocateScratch(largest.width, largest.height, &worker_scratch);
  }
}

OrbExtractor::OrbExtractor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

OrbExtractor::~OrbExtractor() {
  if (impl_ && impl_->worker.joinable()) {
    {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      impl_->stop = true;
    }
    impl_->wake.notify_one();
    impl_->worker.join();
  }
}

Result<std::unique_ptr<OrbExtractor>> OrbExtractor::Create(const OrbExtractorOptions& options, Isa isa) {
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  if (!IsaSupported(isa)) {
    return Status::Unsupported("ORB extractor: this CPU does not run ISA '" + std::string(IsaName(isa)) + "'");
  }
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->kernels = SelectOrbKernels(isa);
  Impl* raw = impl.get();
  if (options.two_threads) {
    try {
      raw->worker = std::thread([raw] { raw->WorkerLoop(); });
    } catch (const std::system_error& e) {
      return Status::Internal(std::string("ORB extractor: cannot start the second thread: ") + e.what());
    }
  }
  return std::unique_ptr<OrbExtractor>(new OrbExtractor(std::move(impl)));
}

const OrbExtractorOptions& OrbExtractor::options() const {
  return impl_->options;
}
Isa OrbExtractor::isa() const {
  return impl_->kernels.isa;
}

std::vector<OrbLevelInfo> OrbExtractor::Levels() const {
  std::vector<OrbLevelInfo> out;
  for (const OrbLevel& L : impl_->levels) out.push_back(L.info);
  return out;
}

Status OrbExtractor::Extract(const ImageView& image, OrbFeatures* out) {
  ATTSLAM_CHECK(out != nullptr);
  out->keypoints.clear();
  out->descriptors.clear();
  out->timings = {};
  ATTSLAM_RETURN_IF_ERROR(ValidateOrbImage(image, impl_->options));
  Impl& m = *impl_;
  const auto t_start = Clock::now();
  if (image.width != m.width || image.height != m.height) m.Prepare(image.width, image.height);

  OrbLevel& base = m.levels.front();
  base.image = image.data;
  base.stride = image.stride;
  for (std::size_t l = 1; l < m.levels.size() && m.levels[l].info.used; ++l) {
    const auto t0 = Clock::now();
    ResizeLevel(m.kernels, m.levels[l - 1], &m.levels[l]);
    m.levels[l].times.pyramid_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }

  if (!m.worker_levels.empty()) {
    {
      std::lock_guard<std::mutex> lock(m.mutex);
      ++m.generation;
    }
    m.wake.notify_one();
    m.RunLevels(m.own_levels, &m.own_scratch);
    std::unique_lock<std::mutex> lock(m.mutex);
    m.done.wait(lock, [&] { return m.finished == m.generation; });
  } else {
    m.RunLevels(m.own_levels, &m.own_scratch);
  }

  std::size_t total = 0;
  for (const OrbLevel& L : m.levels) total += L.keypoints.size();
  out->keypoints.reserve(total);
  out->descriptors.resize(32 * total);
  std::size_t offset = 0;
  OrbStageTimings& t = out->timings;
  for (std::size_t l = 0; l < m.levels.size(); ++l) {
    OrbLevel& L = m.levels[l];
    for (Keypoint kp : L.keypoints) {
      kp.level = static_cast<int>(l);
      out->keypoints.push_back(kp);
    }
    if (!L.descriptors.empty())
      std::memcpy(out->descriptors.data() + offset, L.descriptors.data(), L.descriptors.size());
    offset += L.descriptors.size();
    if (!L.info.used) continue;
    t.pyramid_ms += L.times.pyramid_ms;
    t.fast_ms += L.times.fast_ms;
    t.distribute_ms += L.times.distribute_ms;
    t.orient_ms += L.times.orient_ms;
    t.blur_ms += L.times.blur_ms;
    t.describe_ms += L.times.describe_ms;
  }
  t.total_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_start).count();
  return Status::Ok();
}

}  // namespace attslam::kernels::orb
