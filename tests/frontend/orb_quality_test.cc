// Extraction quality on real images, against cv::ORB with the same feature count:
// - fountain-P11 (Strecha et al.), adjacent views downscaled to 752 px wide: matches (Hamming, ratio 0.8 and
//   cross-check) that agree with the ground-truth epipolar geometry (Sampson distance below 2 px), over the 10
//   adjacent pairs, at least cv::ORB's count (issue 4), with at least cv::ORB's coverage (30 px cells holding a
//   keypoint). ORB-SLAM's exact quadtree (regions_per_feature 1, edge_threshold 19) reached 1621 vs 1986: with one
//   region per kept corner, untextured regions must contribute corners at the fallback threshold; the defaults
//   (2 regions per corner, border 31) give 2141 with coverage 0.45 vs cv::ORB's 0.26.
// - EuRoC V1_01 frames through the cv::Mat adapter: at least 95% of the 1000 requested features.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "kernels/orb/hamming.h"
#include "runtime/frontend/orb_adapter.h"
#include "runtime/frontend/orb_profile.h"
#include "tests/support/test_data.h"

namespace attslam::frontend {
namespace {

using kernels::orb::OrbExtractor;
using kernels::orb::OrbFeatures;

struct View {
  cv::Mat image;     // 752 px wide, grey
  cv::Matx33d K;     // of the downscaled image
  cv::Matx33d R_cw;  // world to camera
  cv::Vec3d t_cw;
  std::vector<cv::Point2f> ours_pts, cv_pts;
  cv::Mat ours_desc, cv_desc;
};

// Cross-checked nearest neighbours with Lowe's ratio 0.8 (first over second distance).
std::vector<std::pair<int, int>> Match(const cv::Mat& a, const cv::Mat& b) {
  const kernels::orb::HammingKernels h = kernels::orb::SelectHammingKernels(kernels::BestIsa());
  auto best = [&](const cv::Mat& q, const cv::Mat& db, std::vector<int>* idx, std::vector<bool>* pass) {
    std::vector<std::uint32_t> d(static_cast<std::size_t>(db.rows));
    idx->assign(static_cast<std::size_t>(q.rows), -1);
    pass->assign(static_cast<std::size_t>(q.rows), false);
    for (int i = 0; i < q.rows; ++i) {
      if (db.rows < 2) break;
      h.many(q.ptr(i), db.ptr(0), static_cast<std::size_t>(db.rows), db.step[0], d.data());
      std::uint32_t d1 = 1000, d2 = 1000;
      int j1 = -1;
      for (int j = 0; j < db.rows; ++j) {
        const std::uint32_t v = d[static_cast<std::size_t>(j)];
        if (v < d1) {
          d2 = d1;
          d1 = v;
          j1 = j;
        } else if (v < d2) {
          d2 = v;
        }
      }
      (*idx)[static_cast<std::size_t>(i)] = j1;
      (*pass)[static_cast<std::size_t>(i)] = static_cast<double>(d1) < 0.8 * static_cast<double>(d2);
    }
  };
  std::vector<int> ab, ba;
  std::vector<bool> ab_ok, ba_ok;
  best(a, b, &ab, &ab_ok);
  best(b, a, &ba, &ba_ok);
  std::vector<std::pair<int, int>> m;
  for (int i = 0; i < a.rows; ++i) {
    const int j = ab[static_cast<std::size_t>(i)];
    if (j >= 0 && ab_ok[static_cast<std::size_t>(i)] && ba[static_cast<std::size_t>(j)] == i) m.emplace_back(i, j);
  }
  return m;
}

// Fraction of the cell x cell px cells of an image of w x h that hold at least one of `pts`.
double Coverage(const std::vector<cv::Point2f>& pts, int w, int h, int cell) {
  const int cx = (w + cell - 1) / cell, cy = (h + cell - 1) / cell;
  std::vector<char> hit(static_cast<std::size_t>(cx * cy), 0);
  for (const cv::Point2f& p : pts) {
    const int x = std::clamp(static_cast<int>(p.x) / cell, 0, cx - 1),
              y = std::clamp(static_cast<int>(p.y) / cell, 0, cy - 1);
    hit[static_cast<std::size_t>(y * cx + x)] = 1;
  }
  return static_cast<double>(std::count(hit.begin(), hit.end(), 1)) / static_cast<double>(hit.size());
}

// Matches whose Sampson distance to the ground-truth epipolar geometry of (a, b) is below 2 px.
int EpipolarInliers(const View& a, const View& b, const std::vector<cv::Point2f>& pa,
                    const std::vector<cv::Point2f>& pb, const std::vector<std::pair<int, int>>& matches) {
  // x_b^T F x_a = 0 with F = K_b^-T [t]x R K_a^-1, (R, t) taking camera a to camera b.
  const cv::Matx33d R = b.R_cw * a.R_cw.t();
  const cv::Vec3d t = b.t_cw - R * a.t_cw;
  const cv::Matx33d tx(0, -t[2], t[1], t[2], 0, -t[0], -t[1], t[0], 0);
  const cv::Matx33d F = b.K.inv().t() * tx * R * a.K.inv();
  int inliers = 0;
  for (const auto& [i, j] : matches) {
    const cv::Vec3d x(pa[static_cast<std::size_t>(i)].x, pa[static_cast<std::size_t>(i)].y, 1.0);
    const cv::Vec3d y(pb[static_cast<std::size_t>(j)].x, pb[static_cast<std::size_t>(j)].y, 1.0);
    const cv::Vec3d Fx = F * x, Fty = F.t() * y;
    const double e = y.dot(Fx);
    const double sampson = std::abs(e) / std::sqrt(Fx[0] * Fx[0] + Fx[1] * Fx[1] + Fty[0] * Fty[0] + Fty[1] * Fty[1]);
    inliers += sampson < 2.0 ? 1 : 0;
  }
  return inliers;
}

// Issue 4: at least cv::ORB's count of epipolar-consistent matches with the same feature count, without giving up
// the spread of ORB-SLAM's quadtree.
TEST(OrbQuality, FountainEpipolarMatchesAtLeastOpenCvOrbWithWiderCoverage) {
  ATTSLAM_REQUIRE_SHARED_DATA(root, "multiview/fountain-P11");
  std::ifstream cams(root / "cameras_world_to_cam.txt");
  ASSERT_TRUE(cams.good());
  std::ifstream kfile(root / "images" / "K.txt");
  cv::Matx33d K0;
  for (int i = 0; i < 9; ++i) kfile >> K0.val[i];
  ASSERT_NEAR(K0(0, 0), 2759.48, 1e-6);

  kernels::orb::OrbExtractorOptions options;  // 1000 features, 8 levels, 1.2
  auto ex = std::move(OrbExtractor::Create(options, kernels::BestIsa())).value();
  cv::setNumThreads(1);
  cv::Ptr<cv::ORB> cv_orb = MakeOpenCvOrb(options);
  std::vector<View> views;
  std::string line;
  while (std::getline(cams, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string name;
    View v;
    in >> name;
    for (int i = 0; i < 9; ++i) in >> v.R_cw.val[i];
    for (int i = 0; i < 3; ++i) in >> v.t_cw[i];
    const cv::Mat full = cv::imread((root / "images" / name).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(full.empty()) << name;
    const int w = 752, h = static_cast<int>(std::lround(full.rows * 752.0 / full.cols));
    cv::resize(full, v.image, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    // Pixel centres map as x' = (x + 0.5) s - 0.5.
    const double sx = static_cast<double>(w) / full.cols, sy = static_cast<double>(h) / full.rows;
    v.K = cv::Matx33d(K0(0, 0) * sx, 0, (K0(0, 2) + 0.5) * sx - 0.5, 0, K0(1, 1) * sy, (K0(1, 2) + 0.5) * sy - 0.5, 0,
                      0, 1);
    OrbFeatures f;
    ASSERT_TRUE(ExtractOrb(*ex, v.image, &f).ok());
    for (const auto& k : f.keypoints) v.ours_pts.emplace_back(k.x, k.y);
    v.ours_desc = DescriptorMat(f).clone();
    std::vector<cv::KeyPoint> kps;
    cv_orb->detectAndCompute(v.image, cv::noArray(), kps, v.cv_desc);
    for (const auto& k : kps) v.cv_pts.push_back(k.pt);
    views.push_back(std::move(v));
  }
  ASSERT_EQ(views.size(), 11u);
  int ours_total = 0, cv_total = 0;
  double ours_cover = 0, cv_cover = 0;
  for (const View& v : views) {
    ours_cover += Coverage(v.ours_pts, v.image.cols, v.image.rows, 30) / static_cast<double>(views.size());
    cv_cover += Coverage(v.cv_pts, v.image.cols, v.image.rows, 30) / static_cast<double>(views.size());
  }
  std::printf("fountain coverage (30 px cells holding a keypoint, mean over views): attslam %.3f, cv::ORB %.3f\n",
              ours_cover, cv_cover);
  for (std::size_t i = 0; i + 1 < views.size(); ++i) {
    const View &a = views[i], &b = views[i + 1];
    const int ours = EpipolarInliers(a, b, a.ours_pts, b.ours_pts, Match(a.ours_desc, b.ours_desc));
    const int theirs = EpipolarInliers(a, b, a.cv_pts, b.cv_pts, Match(a.cv_desc, b.cv_desc));
    std::printf("fountain %zu-%zu: epipolar-consistent matches attslam %d, cv::ORB %d (features %d / %d)\n", i, i + 1,
                ours, theirs, a.ours_desc.rows, a.cv_desc.rows);
    ours_total += ours;
    cv_total += theirs;
  }
  std::printf("fountain adjacent pairs total: attslam %d, cv::ORB %d\n", ours_total, cv_total);
  RecordProperty("attslam_inliers", ours_total);
  RecordProperty("opencv_inliers", cv_total);
  EXPECT_GE(ours_total, cv_total);
  EXPECT_GE(ours_cover, cv_cover);
  EXPECT_GT(ours_total, 1000);  // real matching, not an empty comparison
}

TEST(OrbQuality, EurocFramesGetAtLeast95PercentOfTheRequestedFeatures) {
  ATTSLAM_REQUIRE_SHARED_DATA(dir, "euroc/V1_01_micro/mav0/cam0/data");
  Result<std::vector<cv::Mat>> frames = LoadImageFolder(dir);
  ASSERT_TRUE(frames.ok()) << frames.status().ToString();
  ASSERT_EQ(frames->size(), 95u);
  auto ex = std::move(OrbExtractor::Create({}, kernels::BestIsa())).value();
  OrbFeatures f;
  std::size_t fewest = 1000000, most = 0;
  for (const cv::Mat& im : *frames) {
    ASSERT_TRUE(ExtractOrb(*ex, im, &f).ok());
    fewest = std::min(fewest, f.size());
    most = std::max(most, f.size());
  }
  std::printf("EuRoC V1_01 95 frames: keypoints per frame min %zu max %zu of 1000 requested\n", fewest, most);
  EXPECT_GE(fewest, 950u);
}

}  // namespace
}  // namespace attslam::frontend
