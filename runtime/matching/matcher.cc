#include "runtime/matching/matcher.h"

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstring>

#include "kernels/common/status.h"

namespace attslam::matching {
namespace {

// chi^2 quantiles at 95%: 1 dof for the distance to an epipolar line, 2 dof for a 2-D reprojection error.
constexpr double kEpipolarChi2 = 3.84;
constexpr double kReprojectionChi2 = 5.991;
// A keypoint of f2 closer than this many pixels (times its level's scale) to the epipole is rejected for
// triangulation: near the epipole the rays of both views are nearly parallel and the depth is unconstrained.
// (ORB-SLAM compares the squared distance with 100 * scale, i.e. 10 sqrt(scale) px; we use 10 scale px, the
// window growing with the keypoint's size as the header states.)
constexpr double kEpipoleMinDistance = 10.0;
// Candidates closer than this (px at the best's level) to the best match of a triangulation search are the same
// image feature, not a twin, for the ratio test.
constexpr double kTwinMinDistance = 3.0;
// f2 candidates per block of the epipolar gate.
constexpr int kGateChunk = 64;
// The gate's mask scan reads byte k of a block as bits 8k..8k+7 of a word.
static_assert(std::endian::native == std::endian::little, "the epipolar gate's mask scan assumes little-endian");

// Bin of the rotation query_angle - ref_angle (degrees), rounded so that a rotation within half a bin of 0 is bin 0.
int RotationBin(float query_angle, float ref_angle, int bins) {
  double rot = std::fmod(static_cast<double>(query_angle) - static_cast<double>(ref_angle), 360.0);
  if (rot < 0.0) rot += 360.0;
  const int bin = static_cast<int>(std::lround(rot * bins / 360.0));
  return bin >= bins ? bin - bins : bin;
}

// Ratio test: the best candidate must be clearly better than the second best (INT_MAX when there is none).
bool PassesRatio(int best, int second, double ratio) {
  return static_cast<double>(best) < ratio * static_cast<double>(second);
}

}  // namespace

Matcher::Matcher(kernels::orb::HammingKernels hamming) : hamming_(hamming) {
  for (std::vector<int>& bin : rot_hist_) bin.reserve(500);
}

void Matcher::ClearRotationHistogram() {
  for (std::vector<int>& bin : rot_hist_) bin.clear();
}

// ORB-SLAM's ComputeThreeMaxima: a consistent camera rotation puts every true match into one bin (two when it
// falls near a bin edge); the second and third bins survive only when they hold at least 10% of the first.
template <typename Undo>
int Matcher::ApplyOrientationCheck(Undo undo) {
  int max1 = 0, max2 = 0, max3 = 0;
  int ind1 = -1, ind2 = -1, ind3 = -1;
  for (int i = 0; i < kRotationBins; ++i) {
    const int s = static_cast<int>(rot_hist_[i].size());
    if (s > max1) {
      max3 = max2, ind3 = ind2;
      max2 = max1, ind2 = ind1;
      max1 = s, ind1 = i;
    } else if (s > max2) {
      max3 = max2, ind3 = ind2;
      max2 = s, ind2 = i;
    } else if (s > max3) {
      max3 = s, ind3 = i;
    }
  }
  if (max2 < 0.1 * max1) {
    ind2 = ind3 = -1;
  } else if (max3 < 0.1 * max1) {
    ind3 = -1;
  }
  int undone = 0;
  for (int i = 0; i < kRotationBins; ++i) {
    if (i == ind1 || i == ind2 || i == ind3) continue;
    for (const int entry : rot_hist_[i]) undone += undo(entry) ? 1 : 0;
  }
  return undone;
}

int Matcher::SearchForInitialization(const frontend::FrameFeatures& f1, const frontend::FrameFeatures& f2,
                                     std::vector<Eigen::Vector2d>* prev_matched, double window, double ratio,
                                     std::vector<int>* matches12) {
  const std::size_t n1 = f1.size(), n2 = f2.size();
  ATTSLAM_CHECK(prev_matched->size() == n1);
  matches12->assign(n1, kNoMatch);
  distances_.assign(n2, INT_MAX);  // distance of f2 keypoint's current match
  matched_.assign(n2, kNoMatch);   // its f1 keypoint
  int count = 0;
  for (std::size_t i1 = 0; i1 < n1; ++i1) {
    if (f1.level(i1) > 0) continue;
    const Eigen::Vector2d& p = (*prev_matched)[i1];
    f2.FeaturesInArea(p.x(), p.y(), window, 0, 0, &area_);
    const std::uint8_t* d1 = f1.descriptor(i1);
    int best = INT_MAX, second = INT_MAX, best_i2 = kNoMatch;
    for (const int i2 : area_) {
      const int dist = static_cast<int>(hamming_.one(d1, f2.descriptor(i2)));
      // An f2 keypoint already holding an equal or better match is no candidate at all (ORB-SLAM).
      if (distances_[i2] <= dist) continue;
      if (dist < best) {
        second = best;
        best = dist, best_i2 = i2;
      } else if (dist < second) {
        second = dist;
      }
    }
    if (best > kLowThreshold || !PassesRatio(best, second, ratio)) continue;
    if (matched_[best_i2] != kNoMatch) {
      (*matches12)[matched_[best_i2]] = kNoMatch;
      --count;
    }
    (*matches12)[i1] = best_i2;
    matched_[best_i2] = static_cast<int>(i1);
    distances_[best_i2] = best;
    ++count;
  }

  // The histogram is built from the final matches: replaced ones must not vote.
  ClearRotationHistogram();
  for (std::size_t i1 = 0; i1 < n1; ++i1) {
    const int i2 = (*matches12)[i1];
    if (i2 == kNoMatch) continue;
    rot_hist_[RotationBin(f2.keypoints[i2].angle, f1.keypoints[i1].angle, kRotationBins)].push_back(
        static_cast<int>(i1));
  }
  count -= ApplyOrientationCheck([matches12](int i1) {
    (*matches12)[i1] = kNoMatch;
    return true;
  });

  for (std::size_t i1 = 0; i1 < n1; ++i1) {
    if ((*matches12)[i1] != kNoMatch) (*prev_matched)[i1] = f2.undistorted[(*matches12)[i1]];
  }
  return count;
}

int Matcher::SearchByProjection(const frontend::FrameFeatures& query, std::span<const ProjectedFeature> refs,
                                const ProjectionSearchOptions& options, std::vector<int>* keypoint_to_ref) {
  ATTSLAM_CHECK(keypoint_to_ref->size() == query.size());
  std::vector<int>& owner = *keypoint_to_ref;
  if (options.check_orientation) ClearRotationHistogram();
  int count = 0;
  for (std::size_t r = 0; r < refs.size(); ++r) {
    const ProjectedFeature& ref = refs[r];
    ATTSLAM_CHECK(ref.descriptor != nullptr);
    query.FeaturesInArea(ref.uv.x(), ref.uv.y(), ref.radius, std::max(0, ref.min_level), ref.max_level, &area_);
    int best = INT_MAX, second = INT_MAX, best_level = -1, second_level = -1, best_k = kNoMatch;
    for (const int k : area_) {
      if (owner[k] != kNoMatch) continue;
      const int dist = static_cast<int>(hamming_.one(ref.descriptor, query.descriptor(k)));
      if (dist < best) {
        second = best, second_level = best_level;
        best = dist, best_level = query.level(k), best_k = k;
      } else if (dist < second) {
        second = dist, second_level = query.level(k);
      }
    }
    if (best > options.max_distance) continue;
    // Candidates at different levels are different image structures seen at different scales, so a close
    // second at another level is not evidence of ambiguity (ORB-SLAM's local-map rule).
    const bool apply_ratio = !options.ratio_only_same_level || best_level == second_level;
    if (apply_ratio && !PassesRatio(best, second, options.ratio)) continue;
    owner[best_k] = static_cast<int>(r);
    ++count;
    if (options.check_orientation && ref.angle >= 0.0f) {
      rot_hist_[RotationBin(query.keypoints[best_k].angle, ref.angle, kRotationBins)].push_back(best_k);
    }
  }
  if (options.check_orientation) {
    count -= ApplyOrientationCheck([&owner](int k) {
      owner[k] = kNoMatch;
      return true;
    });
  }
  return count;
}

int Matcher::SearchForTriangulation(const frontend::FrameFeatures& f1, const frontend::FrameFeatures& f2,
                                    const Eigen::Matrix3d& F21, const Eigen::Vector2d* epipole2,
                                    const frontend::ScalePyramid& pyramid, std::span<const std::uint8_t> use1,
                                    std::span<const std::uint8_t> use2, std::vector<std::pair<int, int>>* pairs,
                                    double ratio) {
  const std::size_t n1 = f1.size(), n2 = f2.size();
  ATTSLAM_CHECK(ratio > 0 && ratio <= 1);
  ATTSLAM_CHECK(use1.size() == n1 && use2.size() == n2);

  // Usable f2 keypoints, away from the epipole (a per-keypoint test, independent of x1), packed for the gate.
  cand_index_.clear();
  cand_x_.clear();
  cand_y_.clear();
  cand_max_d2_.clear();
  for (std::size_t i2 = 0; i2 < n2; ++i2) {
    if (!use2[i2]) continue;
    const int level = f2.level(i2);
    ATTSLAM_CHECK(level >= 0 && level < static_cast<int>(pyramid.sigma2.size()));
    const Eigen::Vector2d& x2 = f2.undistorted[i2];
    if (epipole2 != nullptr) {
      const double min_d = kEpipoleMinDistance * pyramid.scale[level];
      if ((x2 - *epipole2).squaredNorm() < min_d * min_d) continue;
    }
    cand_index_.push_back(static_cast<int>(i2));
    cand_x_.push_back(static_cast<float>(x2.x()));
    cand_y_.push_back(static_cast<float>(x2.y()));
    cand_max_d2_.push_back(static_cast<float>(kEpipolarChi2 * pyramid.sigma2[level]));
  }
  // Padding to whole chunks with a negative threshold, which no squared distance passes, keeps the gate loop
  // free of a tail.
  while (cand_index_.size() % kGateChunk != 0) {
    cand_index_.push_back(kNoMatch);
    cand_x_.push_back(0.0f);
    cand_y_.push_back(0.0f);
    cand_max_d2_.push_back(-1.0f);
  }
  const int m = static_cast<int>(cand_index_.size());
  const float* xs = cand_x_.data();
  const float* ys = cand_y_.data();
  const float* max_d2 = cand_max_d2_.data();

  matches12_.assign(n1, kNoMatch);
  distances_.assign(n2, INT_MAX);
  matched_.assign(n2, kNoMatch);
  int count = 0;
  for (std::size_t i1 = 0; i1 < n1; ++i1) {
    if (!use1[i1]) continue;
    // Epipolar line of x1 in image 2, l = F21 x1, scaled to unit normal so that l . x2 is the signed distance.
    const Eigen::Vector3d l = F21 * f1.undistorted[i1].homogeneous();
    const double norm2 = l.head<2>().squaredNorm();
    if (norm2 == 0.0) continue;
    const double inv_norm = 1.0 / std::sqrt(norm2);
    const float a = static_cast<float>(l.x() * inv_norm), b = static_cast<float>(l.y() * inv_norm),
                c = static_cast<float>(l.z() * inv_norm);
    const std::uint8_t* d1 = f1.descriptor(i1);
    int best = kLowThreshold + 1, best_i2 = kNoMatch;
    line_candidates_.clear();
    // The gate costs a few flops per pair and passes ~1% of them; only those pay for a Hamming distance. It
    // writes a byte mask per chunk (a branch-free loop the compiler vectorises), scanned eight bytes at a time.
    for (int j0 = 0; j0 < m; j0 += kGateChunk) {
      alignas(8) std::uint8_t pass[kGateChunk];
      for (int j = 0; j < kGateChunk; ++j) {
        const float e = a * xs[j0 + j] + b * ys[j0 + j] + c;
        pass[j] = static_cast<std::uint8_t>(e * e < max_d2[j0 + j]);
      }
      for (int w = 0; w < kGateChunk; w += 8) {
        std::uint64_t bits;
        std::memcpy(&bits, pass + w, 8);
        for (; bits != 0; bits &= bits - 1) {
          const int i2 = cand_index_[j0 + w + std::countr_zero(bits) / 8];
          const int dist = static_cast<int>(hamming_.one(d1, f2.descriptor(i2)));
          if (dist < best && dist < distances_[i2]) best = dist, best_i2 = i2;
          if (ratio < 1) line_candidates_.emplace_back(dist, i2);
        }
      }
    }
    if (best_i2 == kNoMatch) continue;
    if (ratio < 1) {
      // A repeated texture puts twins of the true match on the epipolar line, each at a different depth; the
      // nearest in descriptor space is then as likely a twin as the match, and a twin gives a point at a wrong
      // depth that later views of nearby poses confirm. So the best must beat every candidate that is not the
      // same image feature (a keypoint within kTwinMinDistance scale px of it: the same corner at another level
      // or a neighbouring detection) by the ratio. ORB-SLAM2 narrows the candidates with its vocabulary instead.
      const Eigen::Vector2d& xb = f2.undistorted[best_i2];
      const double min_d = kTwinMinDistance * pyramid.scale[f2.level(best_i2)];
      int second = INT_MAX;
      for (const auto& [dist, i2] : line_candidates_) {
        if (i2 == best_i2 || dist >= second) continue;
        if ((f2.undistorted[i2] - xb).squaredNorm() > min_d * min_d) second = dist;
      }
      if (second != INT_MAX && static_cast<double>(best) >= ratio * second) continue;
    }
    // Each f2 keypoint is used at most once: a better match takes it from the previous one.
    if (matched_[best_i2] != kNoMatch) {
      matches12_[matched_[best_i2]] = kNoMatch;
      --count;
    }
    matches12_[i1] = best_i2;
    matched_[best_i2] = static_cast<int>(i1);
    distances_[best_i2] = best;
    ++count;
  }

  ClearRotationHistogram();
  for (std::size_t i1 = 0; i1 < n1; ++i1) {
    const int i2 = matches12_[i1];
    if (i2 == kNoMatch) continue;
    rot_hist_[RotationBin(f2.keypoints[i2].angle, f1.keypoints[i1].angle, kRotationBins)].push_back(
        static_cast<int>(i1));
  }
  count -= ApplyOrientationCheck([this](int i1) {
    matches12_[i1] = kNoMatch;
    return true;
  });

  for (std::size_t i1 = 0; i1 < n1; ++i1) {
    if (matches12_[i1] != kNoMatch) pairs->emplace_back(static_cast<int>(i1), matches12_[i1]);
  }
  return count;
}

void Matcher::FuseSearch(const frontend::FrameFeatures& query, const frontend::ScalePyramid& pyramid,
                         std::span<const FuseCandidate> candidates, std::vector<int>* best) {
  best->assign(candidates.size(), kNoMatch);
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const FuseCandidate& cand = candidates[c];
    ATTSLAM_CHECK(cand.descriptor != nullptr);
    ATTSLAM_CHECK(cand.predicted_level >= 0 && cand.predicted_level < static_cast<int>(pyramid.inv_sigma2.size()));
    query.FeaturesInArea(cand.uv.x(), cand.uv.y(), cand.radius, std::max(0, cand.predicted_level - 1),
                         cand.predicted_level, &area_);
    int best_dist = INT_MAX, best_k = kNoMatch;
    for (const int k : area_) {
      // Reprojection error in units of the keypoint's level noise: chi^2 with 2 dof.
      const double e2 = (cand.uv - query.undistorted[k]).squaredNorm();
      if (e2 * pyramid.inv_sigma2[query.level(k)] > kReprojectionChi2) continue;
      const int dist = static_cast<int>(hamming_.one(cand.descriptor, query.descriptor(k)));
      if (dist < best_dist) best_dist = dist, best_k = k;
    }
    if (best_dist <= kLowThreshold) (*best)[c] = best_k;
  }
}

int MostDistinctiveDescriptor(const Matcher& matcher, std::span<const std::uint8_t* const> descriptors,
                              std::vector<int>* scratch) {
  const std::size_t n = descriptors.size();
  if (n == 0) return kNoMatch;
  if (n <= 2) return 0;  // every median is the self-distance 0 (index (n - 1) / 2 of a sorted row)
  scratch->resize(n * n + n);
  int* dist = scratch->data();  // symmetric n x n
  int* row = dist + n * n;
  for (std::size_t i = 0; i < n; ++i) {
    dist[i * n + i] = 0;
    for (std::size_t j = i + 1; j < n; ++j) {
      const int d = static_cast<int>(matcher.Distance(descriptors[i], descriptors[j]));
      dist[i * n + j] = d;
      dist[j * n + i] = d;
    }
  }
  // The median over a row that includes the self-distance, as ORB-SLAM's ComputeDistinctiveDescriptors.
  const std::size_t mid = (n - 1) / 2;
  int best_median = INT_MAX, best_i = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::copy(dist + i * n, dist + (i + 1) * n, row);
    std::nth_element(row, row + mid, row + n);
    if (row[mid] < best_median) best_median = row[mid], best_i = static_cast<int>(i);
  }
  return best_i;
}

}  // namespace attslam::matching
