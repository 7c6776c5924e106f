// Attention-SLAM's weights reach the bundle adjustments of mapping (issue 14's acceptance, mapping part): a
// cluster of wrong matches in a region of saliency 0 of one keyframe pulls the initial two-view BA and the local BA
// by an amount derived below, with the weights w = (p + b) / 255 of saliency::KeypointWeights and without them.
// The tests drive LocalMapper with the messages tracking sends (InitialMapMessage, NewKeyFrameMessage), whose
// KeyFrameData::weights hold the weights, and read back the problem the optimiser received and solved
// (LocalMapper::last_ba_problem).
//
// Geometry. Parallel cameras (identity rotation) centred on the x axis: kf1 at 0, kf2 at B = 0.4 m, kf3 at 2B.
// The "cluster view" c is kf2 in the initial BA and kf3 in the local BA; in its image, pixels relative to the
// principal point, and depth Z (the same in every view):
//   W, the cluster: 4 points at (+-40, +-100) px, Z_W = 3.6 m; c's keypoints of them are d = 2 px down (v + 2);
//   C, the rest:    near layer, Z = 3 m: 8 at (+-150 | +-250, +-100);
//                   far layer,  Z = 6 m: 4 at (+-150 | +-250, 0) and 4 at (+-200, +-141.42); exact in every view.
// Each set and layer is symmetric under x -> -x and y -> -y in c's image and has mean y^2 = m^2 = (100 px / fy)^2.
// c's saliency map is 0 over |u - cx| <= 90, |v - cy| <= 125 (all of W, none of C), 255 elsewhere; the other
// keyframes' maps are 255 everywhere (the wrong keypoints are c's).
//
// Prediction: the optimum to first order in d, i.e. a solution of the normal equations linearised at the truth
// (kf1 fixed as the gauge; the scale stays free, see below). The offsets lie across the epipolar lines (the
// baseline is along x), so the points cannot absorb them in depth. Candidate: c translates by t_y along its y,
// which moves its v by a_j = fy t_y q_j (q = 1 / Z), and point j by dY_j, which moves v by b_j in every view;
// nothing else moves. u does not change, so only the v rows carry residuals: r = b_j in the other views,
// b_j + a_j - d_j in c (d_j = d on W, 0 on C).
//   point j, Y:  sum over its views of w r = 0:  b_j = w_c (d_j - a_j) / W_j, W_j the sum of the point's weights,
//                r_c,j = (a_j - d_j) (W_j - w_c) / W_j;
//   point j, X:  dv / dX = 0;   point j, Z: dv / dZ = -fy y q is the same in every view (parallel cameras), so this
//                is -y q times the Y equation: 0;
//   camera c:    rho_j = w_c r_c,j = h_j (a_j - d_j), h_j = w_c (W_j - w_c) / W_j (the pull of point j on c); its
//                v rows along (t_x, t_y, t_z, w_x, w_y, w_z) are fy (0, q, -q y, -(1 + y^2), x y, x):
//     t_y:         sum rho_j q_j = 0, which is  t_y = (sum_j h_j d_j q_j) / (fy sum_j h_j q_j^2);
//     t_z, w_y, w_z: sum rho q y, sum rho x y, sum rho x vanish by the symmetry (h, d constant on W and on C);
//     w_x:         with rho_C = h_C fy t_y q and t_y as above, h_W n_W (fy t_y q_W - d) = -h_C fy t_y sum_C q^2 / q_W
//                  and sum rho (1 + y^2) = h_C fy t_y [sum_C q (1 + y^2) - (1 + m^2) sum_C q^2 / q_W], which is 0
//                  for two equal layers of mean y^2 = m^2 when Z_W = (q_near^2 + q_far^2)^-1 (q_near + q_far) =
//                  3.6 m: the reason for the cluster's depth (at one depth for all, the scene would be a plane and
//                  t_y against w_x a weak direction that amplifies second-order terms many times);
//   camera k (the local BA's kf2, free): the same rows in (x_k, y), x_k = x_c + (c_c - c_k) q, on
//                rho_kj = w_k b_j = -rho_j w_k / (W_j - w_c) = -rho_j / 2 (kf1 and kf2 weigh each point alike): the
//                sums are -1/2 (the ones above + (c_c - c_k) times sum rho q or sum rho q y): all 0.
// So, to first order, c translates by t_y and nothing else moves, and point j's image moves b_j px in v.
// The scale of a monocular BA with one fixed keyframe is free: the solution may add alpha (t_k, p_j) (every free
// translation and point scaled about kf1). The checks do not see it: the translations are along x, where the
// length is not checked, and kf1's image of a point does not change.
// Second order: the neglected terms are products of first-order moves, the largest relative one being the tilt
// eps = t_y / B_c of c's baseline (0.86 % unweighted in the initial BA). Bounds: t_y within 2 % (measured
// <= 0.4 %); every component predicted 0, as an angle (t_z / B_k, t_y / B_k for another camera, |omega|), within
// 8 % of eps (measured <= 3.6 %); point shifts within 2 % of the cluster's (measured <= 0.9 %).
//
// Schedule: the mapper's own options (the initial BA's 20 Huber iterations; local BA's two stages). At the optimum
// every residual is below 2 px (|r_c| <= 1.98 px on the cluster: chi^2 <= 3.92 < 5.991), so the kernel is quadratic
// there and no observation is classified as an outlier (checked).
//
// Numbers (b = 8; weights as stored, float):
//   initial BA: h = 1/2 everywhere unweighted: t_y = 3.423 mm; weighted h_W = 0.0304, h_C = 0.516: t_y = 0.254 mm,
//               13.47 times less;
//   local BA:   h = 2/3 unweighted: t_y = 3.423 mm (0.951 mm after the initial map's scaling by 1 / 3.6); weighted
//               h_W = 0.0309, h_C = 0.688: 0.194 mm (0.0539 mm scaled), 17.63 times less.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "runtime/mapping/local_mapper.h"
#include "runtime/saliency/keypoint_weights.h"
#include "tests/mapping/mapping_test_util.h"

namespace attslam::mapping {
namespace {

using test_util::Centred;
using test_util::Range;

constexpr double kNear = 3.0, kFar = 6.0, kBaseline = 0.4, kOffset = 2.0, kFloor = 8.0;
// (q_near + q_far) / (q_near^2 + q_far^2), q = 1 / Z: 3.6 m.
constexpr double kClusterDepth = (1.0 / kNear + 1.0 / kFar) / (1.0 / (kNear * kNear) + 1.0 / (kFar * kFar));
constexpr int kCluster = 4, kPoints = 20;

// The weights as KeyFrameData stores them (float): a salient keypoint's (255 + 8) / 255, a zero-saliency
// keypoint's 8 / 255.
const double kSalient = static_cast<float>((255.0 + kFloor) / 255.0);
const double kZero = static_cast<float>(kFloor / 255.0);

// Bounds of the second-order terms (see the top).
constexpr double kTyTolerance = 0.02, kZeroTolerance = 0.08, kPointTolerance = 0.02;

struct Placement {
  double x, y, z;  // cluster-view pixels relative to the principal point; depth
};

// The cluster first (points 0 .. 3), then the near layer, then the far one.
std::vector<Placement> Placements() {
  std::vector<Placement> o;
  for (double sy : {-1.0, 1.0})
    for (double sx : {-1.0, 1.0}) o.push_back({40.0 * sx, 100.0 * sy, kClusterDepth});
  for (double x : {150.0, 250.0})
    for (double sy : {-1.0, 1.0})
      for (double sx : {-1.0, 1.0}) o.push_back({x * sx, 100.0 * sy, kNear});
  for (double x : {150.0, 250.0})
    for (double sx : {-1.0, 1.0}) o.push_back({x * sx, 0.0, kFar});
  for (double sy : {-1.0, 1.0})
    for (double sx : {-1.0, 1.0}) o.push_back({200.0 * sx, 100.0 * std::sqrt(2.0) * sy, kFar});
  return o;
}

cv::Mat UniformMap() {
  return cv::Mat(480, 752, CV_8UC1, cv::Scalar(255));
}

// 0 over |u - cx| <= 90, |v - cy| <= 125.
cv::Mat ClusterViewMap(const Camera& camera) {
  cv::Mat map = UniformMap();
  const int x0 = static_cast<int>(std::lround(camera.cx())) - 90;
  const int y0 = static_cast<int>(std::lround(camera.cy())) - 125;
  map(cv::Rect(x0, y0, 181, 251)).setTo(cv::Scalar(0));
  return map;
}

// The value of `map` at a keypoint (the pixel that contains it, as KeypointWeights reads it).
int SaliencyAt(const cv::Mat& map, const kernels::orb::Keypoint& kp) {
  return map.at<std::uint8_t>(static_cast<int>(std::lround(kp.y)), static_cast<int>(std::lround(kp.x)));
}

// Keyframe i (0-based) centred at (centres[i], 0, 0); keyframe `cluster_view` is c.
class WeightedBaScene {
 public:
  WeightedBaScene(std::vector<double> centres, int cluster_view) : centres_(std::move(centres)), view_(cluster_view) {
    const Camera& cam = scene_.camera();
    for (const Placement& o : Placements()) {
      scene_.AddPoint({centres_[view_] + o.x / cam.fx() * o.z, o.y / cam.fy() * o.z, o.z});
    }
  }

  const Camera& camera() const { return scene_.camera(); }
  int cluster_view() const { return view_; }
  double baseline(int i) const { return centres_[i]; }  // from kf1
  // The true pose, in a map scaled by `scale`.
  SE3d Pose(int i, double scale = 1.0) const { return Centred({centres_[i] * scale, 0, 0}); }
  const Eigen::Vector3d& point(int j) const { return scene_.point(j); }
  cv::Mat Map(int i) const { return i == view_ ? ClusterViewMap(camera()) : UniformMap(); }

  // Keyframe i's data: keypoint j sees point j; in c the cluster's keypoints are d px down. Weights from the
  // keyframe's saliency map when `weighted`, else 1 (the baseline).
  std::shared_ptr<map::KeyFrameData> KeyFrame(int i, bool weighted) const {
    auto d = scene_.Observe(i + 1, Pose(i), Range(0, kPoints));
    if (i == view_) {
      for (int j = 0; j < kCluster; ++j) {
        d->features.undistorted[j].y() += kOffset;
        d->features.keypoints[j].y += static_cast<float>(kOffset);
      }
    }
    if (weighted) {
      EXPECT_TRUE(saliency::KeypointWeights(Map(i), d->features.keypoints, {.floor = kFloor}, &d->weights).ok());
    }
    return d;
  }

 private:
  test_util::Scene scene_{3};
  std::vector<double> centres_;
  int view_;
};

// The pull of a point on c: h = w_c (W - w_c) / W, `others` = W - w_c.
double Pull(double w_c, double others) {
  return w_c * others / (w_c + others);
}

// t_y = (sum_j h_j d_j q_j) / (fy sum_j h_j q_j^2) with h = h_w on the cluster, h_c on the rest, in the scene's
// metres: the h-weighted least-squares fit of the pixel offsets d_j by the shifts fy t_y / Z_j.
double PredictedTy(double h_w, double h_c, double fy) {
  double num = 0, den = 0;
  const std::vector<Placement> placements = Placements();
  for (int j = 0; j < kPoints; ++j) {
    const double h = j < kCluster ? h_w : h_c, d = j < kCluster ? kOffset : 0.0, q = 1.0 / placements[j].z;
    num += h * d * q;
    den += h * q * q;
  }
  return num / (fy * den);
}

std::unique_ptr<LocalMapper> MakeMapper(const Camera& camera) {
  LocalMapperOptions o;       // the mapper's schedule
  o.initial_min_points = 10;  // 20 points here (ORB-SLAM's 100 is about real initialisations)
  return std::make_unique<LocalMapper>(
      o, camera, test_util::Pyramid(), kernels::Isa::kScalar, [](std::shared_ptr<const map::LocalMapSnapshot>) {},
      nullptr);
}

// The weights each keyframe's map gives at point j's keypoint.
struct PointWeights {
  double cluster_view, other;
};
PointWeights WeightsOf(int j, bool weighted) {
  if (!weighted) return {1.0, 1.0};
  return {j < kCluster ? kZero : kSalient, kSalient};
}

// The prediction for one solve, in the map's metres (`scale`: the initial map's scaling, 1 for the initial BA).
struct Prediction {
  double t_y;  // of c
  double eps;  // t_y / B_c, the tilt of c's baseline
};

// The solved problem against the prediction: camera `cameras[i]` is keyframe i; every free camera's
// D = T_solved T_true^-1 has translation (scale, t_y on c / 0 elsewhere, 0) and no rotation; the points' images in
// kf1 move by b_j = w_c (d_j - a_j) / W_j px in v, 0 in u. `others`: the number of views besides c.
void ExpectPrediction(const WeightedBaScene& scene, const kernels::ba::Problem& p, const std::vector<int>& cameras,
                      double scale, bool weighted, const Prediction& pred) {
  const int c = scene.cluster_view(), others = c;  // the views before c
  for (int i = 1; i <= c; ++i) {
    const kernels::ba::Camera& cam = p.cameras[cameras[i]];
    ASSERT_FALSE(cam.fixed) << i;
    const SE3d D = SE3d(cam.q_c_w, cam.t_c_w) * scene.Pose(i, scale).inverse();
    const double B = scene.baseline(i) * scale;
    if (i == c) {
      EXPECT_NEAR(D.translation().y(), pred.t_y, kTyTolerance * pred.t_y);
    } else {
      EXPECT_LT(std::abs(D.translation().y()) / B, kZeroTolerance * pred.eps) << i;
    }
    EXPECT_LT(std::abs(D.translation().z()) / B, kZeroTolerance * pred.eps) << i;
    EXPECT_LT(LogSO3(D.unit_quaternion()).norm(), kZeroTolerance * pred.eps) << i;
  }
  const double fy = scene.camera().fy();
  const std::vector<Placement> placements = Placements();
  const PointWeights wc = WeightsOf(0, weighted);
  const double b_cluster =
      wc.cluster_view * (kOffset - fy * pred.t_y / (placements[0].z * scale)) / (wc.cluster_view + others * wc.other);
  for (int j = 0; j < kPoints; ++j) {
    const PointWeights w = WeightsOf(j, weighted);
    const double a = fy * pred.t_y / (placements[j].z * scale);
    const double b = w.cluster_view * ((j < kCluster ? kOffset : 0.0) - a) / (w.cluster_view + others * w.other);
    const Eigen::Vector2d shift = test_util::Project(scene.camera(), SE3d(), p.points[j].p_w) -
                                  test_util::Project(scene.camera(), SE3d(), scale * scene.point(j));
    EXPECT_NEAR(shift.y(), b, kPointTolerance * b_cluster) << "point " << j;
    EXPECT_NEAR(shift.x(), 0.0, kPointTolerance * b_cluster) << "point " << j;
  }
}

// Every observation of the solved problem: point j seen by keyframes 0 .. views-1 in that order (their insertion
// order), with information 1 (level 0), the weight keyframe i's map gives its keypoint (hand value: 0 under the
// cluster in c, 255 elsewhere, so (p + b) / 255) or 1, and not an outlier. Returns the camera index of each
// keyframe.
std::vector<int> ExpectReceivedWeights(const WeightedBaScene& scene, const kernels::ba::Problem& p, int views,
                                       bool weighted) {
  EXPECT_EQ(p.points.size(), static_cast<std::size_t>(kPoints));
  EXPECT_EQ(p.observations.size(), static_cast<std::size_t>(views * kPoints));
  std::vector<int> cameras(views);
  for (int i = 0; i < views; ++i) cameras[i] = p.observations[i].camera;
  if (p.observations.size() != static_cast<std::size_t>(views * kPoints)) return cameras;
  for (int j = 0; j < kPoints; ++j) {
    for (int i = 0; i < views; ++i) {
      const kernels::ba::Observation& o = p.observations[views * j + i];
      EXPECT_EQ(o.point, j);
      EXPECT_EQ(o.camera, cameras[i]);
      EXPECT_EQ(o.information, 1.0);
      EXPECT_FALSE(o.outlier) << "point " << j << " view " << i;
      const int hand = i == scene.cluster_view() && j < kCluster ? 0 : 255;
      if (weighted) {
        EXPECT_EQ(SaliencyAt(scene.Map(i), scene.KeyFrame(i, false)->features.keypoints[j]), hand);
        EXPECT_FLOAT_EQ(static_cast<float>(o.weight), static_cast<float>((hand + kFloor) / 255.0))
            << "point " << j << " view " << i;
      } else {
        EXPECT_EQ(o.weight, 1.0);
      }
    }
  }
  return cameras;
}

// kf1 and kf2 (c) as a two-view initialisation hands them over: the true pose and points.
map::InitialMapMessage InitialMap(const WeightedBaScene& scene, bool weighted) {
  map::InitialMapMessage m;
  m.map_id = 1;
  m.kf1 = scene.KeyFrame(0, weighted);
  m.kf2 = scene.KeyFrame(1, weighted);
  m.T_c2_w = scene.Pose(1);
  for (int j = 0; j < kPoints; ++j) {
    m.points_w.push_back(scene.point(j));
    m.keypoints.emplace_back(j, j);
  }
  return m;
}

class WeightedInitialBa : public ::testing::Test {
 protected:
  WeightedInitialBa() : scene_({0.0, kBaseline}, 1) {}

  // The initial BA's problem as the optimiser left it (before the scaling to median depth 1).
  const kernels::ba::Problem& Run(bool weighted) {
    mapper_ = MakeMapper(scene_.camera());
    mapper_->Process(InitialMap(scene_, weighted), false);
    EXPECT_EQ(mapper_->stats().failed_initial_maps, 0);
    EXPECT_EQ(mapper_->map_points(), kPoints);  // nothing erased as an outlier
    return mapper_->last_ba_problem();
  }

  Prediction Predict(bool weighted) const {
    const PointWeights w = WeightsOf(0, weighted), rest = WeightsOf(kCluster, weighted);
    const double t_y =
        PredictedTy(Pull(w.cluster_view, w.other), Pull(rest.cluster_view, rest.other), scene_.camera().fy());
    return {t_y, t_y / kBaseline};
  }

  WeightedBaScene scene_;
  std::unique_ptr<LocalMapper> mapper_;
};

TEST_F(WeightedInitialBa, TheBaselineIsPulledByTheClustersShareOfThePull) {
  const kernels::ba::Problem& p = Run(false);
  ASSERT_EQ(p.cameras.size(), 2u);
  EXPECT_TRUE(p.cameras[0].fixed);  // kf1, the gauge
  const std::vector<int> cameras = ExpectReceivedWeights(scene_, p, 2, false);
  EXPECT_EQ(cameras, (std::vector<int>{0, 1}));
  const Prediction pred = Predict(false);
  EXPECT_NEAR(pred.t_y, 3.4228e-3, 1e-7);  // h = 1/2 everywhere
  ExpectPrediction(scene_, p, cameras, 1.0, false, pred);
}

TEST_F(WeightedInitialBa, ZeroSaliencyUnderTheClusterLeavesOnlyTheFloorsPull) {
  const kernels::ba::Problem& p = Run(true);
  const std::vector<int> cameras = ExpectReceivedWeights(scene_, p, 2, true);
  const Prediction pred = Predict(true);
  EXPECT_NEAR(Pull(kZero, kSalient), (8.0 * 263.0) / (255.0 * 271.0), 1e-8);  // h_W
  EXPECT_NEAR(Pull(kSalient, kSalient), 263.0 / 510.0, 1e-8);                 // h_C
  EXPECT_NEAR(pred.t_y, 2.5405e-4, 1e-8);
  ExpectPrediction(scene_, p, cameras, 1.0, true, pred);

  // Against the baseline: the tilt of kf2's baseline, the scale-free error of the solution, shrinks by the ratio
  // of the two predictions, 13.47.
  const Prediction base = Predict(false);
  const double tilt_w = (SE3d(p.cameras[1].q_c_w, p.cameras[1].t_c_w) * scene_.Pose(1).inverse()).translation().y();
  const kernels::ba::Problem& u = Run(false);
  const double tilt_u = (SE3d(u.cameras[1].q_c_w, u.cameras[1].t_c_w) * scene_.Pose(1).inverse()).translation().y();
  EXPECT_NEAR(tilt_u / tilt_w, base.t_y / pred.t_y, 2 * kTyTolerance * base.t_y / pred.t_y);
  EXPECT_NEAR(base.t_y / pred.t_y, 13.47, 0.01);
}

class WeightedLocalBa : public ::testing::Test {
 protected:
  WeightedLocalBa() : scene_({0.0, kBaseline, 2 * kBaseline}, 2) {}

  // A clean initial map of kf1, kf2, then kf3 (c) matched to all its points: the local BA's problem as the
  // optimiser left it. The initial map is exact, so its BA leaves it as it is, and it is scaled to kf1's median
  // depth 1 (3.6 m: 1 / 3.6), read back from kf2's pose.
  const kernels::ba::Problem& Run(bool weighted) {
    mapper_ = MakeMapper(scene_.camera());
    mapper_->Process(InitialMap(scene_, weighted), false);
    EXPECT_EQ(mapper_->stats().failed_initial_maps, 0);
    scale_ = -mapper_->KeyFrames()[1].T_c_w.translation().x() / kBaseline;
    EXPECT_NEAR(scale_, 1.0 / kClusterDepth, 1e-9);
    map::NewKeyFrameMessage k;
    k.map_id = 1;
    k.data = scene_.KeyFrame(2, weighted);
    k.T_c_w = scene_.Pose(2, scale_);
    for (int j = 0; j < kPoints; ++j) k.point_ids.push_back(j);  // the initial map's points, ids in message order
    mapper_->Process(k, false);
    EXPECT_EQ(mapper_->stats().local_ba_runs, 1);
    EXPECT_EQ(mapper_->stats().points_created, kPoints);  // nothing triangulated or fused: the window is the 20
    EXPECT_EQ(mapper_->map_points(), kPoints);            // and nothing erased as an outlier
    return mapper_->last_ba_problem();
  }

  Prediction Predict(bool weighted) const {
    const PointWeights w = WeightsOf(0, weighted), rest = WeightsOf(kCluster, weighted);
    const double t_y = scale_ * PredictedTy(Pull(w.cluster_view, 2 * w.other), Pull(rest.cluster_view, 2 * rest.other),
                                            scene_.camera().fy());
    return {t_y, t_y / (2 * kBaseline * scale_)};
  }

  WeightedBaScene scene_;
  double scale_ = 1.0;
  std::unique_ptr<LocalMapper> mapper_;
};

TEST_F(WeightedLocalBa, TheBaselineIsPulledByTheClustersShareOfThePull) {
  const kernels::ba::Problem& p = Run(false);
  ASSERT_EQ(p.cameras.size(), 3u);
  const std::vector<int> cameras = ExpectReceivedWeights(scene_, p, 3, false);
  EXPECT_EQ(cameras[2], 0);                  // the window starts with the new keyframe
  EXPECT_TRUE(p.cameras[cameras[0]].fixed);  // kf1, the gauge; kf2 and kf3 free
  const Prediction pred = Predict(false);
  EXPECT_NEAR(pred.t_y, 3.4228e-3 / 3.6, 1e-7);  // h = 2/3 everywhere: the initial BA's amount, scaled
  ExpectPrediction(scene_, p, cameras, scale_, false, pred);
}

TEST_F(WeightedLocalBa, ZeroSaliencyUnderTheClusterLeavesOnlyTheFloorsPull) {
  const kernels::ba::Problem& p = Run(true);
  const std::vector<int> cameras = ExpectReceivedWeights(scene_, p, 3, true);
  EXPECT_TRUE(p.cameras[cameras[0]].fixed);
  const Prediction pred = Predict(true);
  EXPECT_NEAR(Pull(kZero, 2 * kSalient), (8.0 / 255.0) * (526.0 / 534.0), 1e-8);  // h_W
  EXPECT_NEAR(Pull(kSalient, 2 * kSalient), 2.0 * 263.0 / 765.0, 1e-8);           // h_C
  EXPECT_NEAR(pred.t_y, 1.9414e-4 / 3.6, 1e-8);
  ExpectPrediction(scene_, p, cameras, scale_, true, pred);

  // Against the baseline: kf3's tilt shrinks by the ratio of the predictions, 17.63.
  const Prediction base = Predict(false);
  const SE3d T3 = scene_.Pose(2, scale_);
  const double tilt_w =
      (SE3d(p.cameras[cameras[2]].q_c_w, p.cameras[cameras[2]].t_c_w) * T3.inverse()).translation().y();
  const kernels::ba::Problem& u = Run(false);
  const double tilt_u =
      (SE3d(u.cameras[cameras[2]].q_c_w, u.cameras[cameras[2]].t_c_w) * T3.inverse()).translation().y();
  EXPECT_NEAR(tilt_u / tilt_w, base.t_y / pred.t_y, 2 * kTyTolerance * base.t_y / pred.t_y);
  EXPECT_NEAR(base.t_y / pred.t_y, 17.63, 0.01);
}

}  // namespace
}  // namespace attslam::mapping
