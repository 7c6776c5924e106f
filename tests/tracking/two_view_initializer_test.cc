// TwoViewInitializer on two hand-built frames of a known scene: 300 points in front of camera 1 (the world frame),
// seen again by camera 2 after a known motion; frame 2's keypoints are shuffled, so the message's keypoint pairs
// must follow the true correspondences. Each step of Add (no reference, reference set, restarted, solve failed,
// map made) and the InitialMapMessage it builds: ids, frames, T_c2_w (|t| = 1), the points in that scale.
#include "runtime/tracking/two_view_initializer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <random>
#include <thread>
#include <vector>

#include "runtime/tracking/init_worker.h"
#include "tests/tracking/tracking_test_util.h"

namespace attslam::tracking {
namespace {

using namespace test_util;  // NOLINT(build/namespaces)

// Camera 2 seen from camera 1: centre (0.25, 0.02, 0.05) m, turned by about one degree.
SE3d TrueT_c2_c1() {
  const SE3d T_c1_c2(ExpSO3(Eigen::Vector3d(0.008, -0.017, 0.005)), Eigen::Vector3d(0.25, 0.02, 0.05));
  return T_c1_c2.inverse();
}

bool Inside(const Eigen::Vector2d& uv) { return uv.x() > 10 && uv.x() < 742 && uv.y() > 10 && uv.y() < 470; }

struct Scene {
  std::vector<Eigen::Vector3d> points;  // camera-1 = world frame
  std::vector<int> perm;                // point i is keypoint i of frame 1 and keypoint perm[i] of frame 2
  TrackedFrame f1, f2;
};

Scene MakeScene(int n = 300) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(30, 720), v(30, 450), depth(3, 8);
  Scene s;
  const SE3d T21 = TrueT_c2_c1();
  std::vector<Descriptor> d;
  while (static_cast<int>(s.points.size()) < n) {
    const double z = depth(rng);
    const Eigen::Vector3d p((u(rng) - kCx) / kFx * z, (v(rng) - kCy) / kFy * z, z);
    if (!Inside(Pixel(T21, p))) continue;
    s.points.push_back(p);
    d.push_back(RandomDescriptor(rng));
  }
  s.perm.resize(n);
  std::iota(s.perm.begin(), s.perm.end(), 0);
  std::shuffle(s.perm.begin(), s.perm.end(), rng);
  std::vector<int> inverse(n);
  for (int i = 0; i < n; ++i) inverse[s.perm[i]] = i;
  for (int i = 0; i < n; ++i) AddKeypoint(&s.f1, Pixel(SE3d(), s.points[i]), d[i]);
  for (int k = 0; k < n; ++k) AddKeypoint(&s.f2, Pixel(T21, s.points[inverse[k]]), d[inverse[k]]);
  Finish(&s.f1);
  Finish(&s.f2);
  s.f1.index = 10;
  s.f1.stamp = 1000;
  s.f2.index = 12;
  s.f2.stamp = 1200;
  return s;
}

// ORB-SLAM's: > 100 keypoints, >= 100 matches, 100 px window, ratio 0.9; and no solve standing still.
TwoViewInitializerOptions MakeOptions() {
  return TwoViewInitializerOptions{};
}

TwoViewInitializer MakeInitializer(const TwoViewInitializerOptions& o = MakeOptions()) {
  return TwoViewInitializer(o, TestCamera().K(), kernels::orb::SelectHammingKernels(kernels::BestIsa()));
}

TEST(TwoViewInitializer, BuildsTheInitialMapOfTwoFramesOfAKnownScene) {
  Scene s = MakeScene();
  s.f1.weights.assign(s.f1.features.size(), 0.75f);  // whatever the frames carry goes to their keyframes
  TwoViewInitializer init = MakeInitializer();
  KeyFrameIds ids;
  for (int i = 0; i < 5; ++i) ids.Next();  // ids count across maps: the next two are 5 and 6
  map::InitialMapMessage message;
  InitTimings timings;
  EXPECT_EQ(init.Add(s.f1, 3, &ids, &message, &timings), InitStep::kReferenceSet);
  EXPECT_TRUE(init.has_reference());
  EXPECT_EQ(init.reference_index(), 10);
  // frames.csv's init columns: the step, its reference, and no solve yet.
  EXPECT_EQ(init.last_attempt().step, InitStep::kReferenceSet);
  EXPECT_EQ(init.last_attempt().reference_index, 10);
  EXPECT_EQ(init.last_attempt().matches, 0);
  EXPECT_FALSE(init.last_attempt().solved);
  ASSERT_EQ(init.Add(s.f2, 3, &ids, &message, &timings), InitStep::kMapMade);
  EXPECT_EQ(init.last_attempt().step, InitStep::kMapMade);
  EXPECT_STREQ(InitStepName(init.last_attempt().step), "map_made");
  EXPECT_EQ(init.last_attempt().reference_index, 10);
  EXPECT_EQ(init.last_attempt().matches, 300);
  EXPECT_TRUE(init.last_attempt().solved);
  EXPECT_GT(init.last_attempt().parallax_deg, 1.0);
  EXPECT_EQ(init.last_attempt().failure, geometry::TwoViewFailure::kNone);
  EXPECT_FALSE(init.has_reference());
  EXPECT_EQ(ids.peek(), 7);

  EXPECT_EQ(message.map_id, 3);
  ASSERT_NE(message.kf1, nullptr);
  ASSERT_NE(message.kf2, nullptr);
  EXPECT_EQ(message.kf1->id, 5);
  EXPECT_EQ(message.kf2->id, 6);
  EXPECT_EQ(message.kf1->frame_index, 10);
  EXPECT_EQ(message.kf1->stamp, 1000);
  EXPECT_EQ(message.kf2->frame_index, 12);
  EXPECT_EQ(message.kf2->stamp, 1200);
  EXPECT_EQ(message.kf1->features.undistorted, s.f1.features.undistorted);
  EXPECT_EQ(message.kf2->features.undistorted, s.f2.features.undistorted);
  EXPECT_EQ(message.kf1->weights, s.f1.weights);
  EXPECT_EQ(message.kf2->weights, s.f2.weights);

  // Monocular scale: |t| = 1, so T_c2_w is the true motion with its translation normalised, and the points are
  // the true ones divided by the true baseline.
  const SE3d truth = TrueT_c2_c1();
  const double baseline = truth.translation().norm();
  EXPECT_LT(message.T_c2_w.unit_quaternion().angularDistance(truth.unit_quaternion()), 1e-6);
  EXPECT_LT((message.T_c2_w.translation() - truth.translation() / baseline).norm(), 1e-6);
  ASSERT_EQ(message.points_w.size(), message.keypoints.size());
  EXPECT_GE(message.keypoints.size(), 270u);  // 90 % of the 300 triangulate
  int previous_i1 = -1;
  for (std::size_t m = 0; m < message.keypoints.size(); ++m) {
    const auto [i1, i2] = message.keypoints[m];
    EXPECT_GT(i1, previous_i1);  // in reference keypoint order
    previous_i1 = i1;
    EXPECT_EQ(i2, s.perm[i1]) << "match " << m;
    EXPECT_LT((message.points_w[m] - s.points[i1] / baseline).norm(), 1e-5 * s.points[i1].norm() / baseline);
  }

  // What stats.json reports of the solve: the reference, the model, every match and every triangulated point, and
  // the depth spread of a scene 3 to 8 m deep (p90 / p10 of the camera-1 depths: within 8 / 3).
  const InitSolve& solve = init.last_solve();
  EXPECT_EQ(solve.reference_index, 10);
  EXPECT_NE(solve.model, geometry::TwoViewModel::kNone);
  EXPECT_EQ(solve.matches, 300);
  EXPECT_EQ(solve.triangulated, static_cast<int>(message.keypoints.size()));
  EXPECT_GT(solve.parallax_deg, 1.0);
  EXPECT_GT(solve.h_ratio, 0.0);
  EXPECT_LT(solve.h_ratio, 1.0);
  EXPECT_GT(solve.depth_spread, 1.5);
  EXPECT_LT(solve.depth_spread, 8.0 / 3.0);
}

TEST(TwoViewInitializer, AReferenceNeedsMoreThanMinFeatures) {
  Scene s = MakeScene(100);  // exactly min_features: not enough
  TwoViewInitializer init = MakeInitializer();
  KeyFrameIds ids;
  map::InitialMapMessage message;
  InitTimings timings;
  EXPECT_EQ(init.Add(s.f1, 0, &ids, &message, &timings), InitStep::kNoReference);
  EXPECT_FALSE(init.has_reference());
  Scene t = MakeScene(101);
  EXPECT_EQ(init.Add(t.f1, 0, &ids, &message, &timings), InitStep::kReferenceSet);
}

TEST(TwoViewInitializer, TooFewFeaturesOrMatchesDropTheReference) {
  Scene s = MakeScene();
  TwoViewInitializer init = MakeInitializer();
  KeyFrameIds ids;
  map::InitialMapMessage message;
  InitTimings timings;
  // A frame of 100 keypoints after the reference: dropped.
  Scene small = MakeScene(100);
  ASSERT_EQ(init.Add(s.f1, 0, &ids, &message, &timings), InitStep::kReferenceSet);
  EXPECT_EQ(init.Add(small.f2, 0, &ids, &message, &timings), InitStep::kRestarted);
  EXPECT_FALSE(init.has_reference());
  // A frame whose descriptors are all different (no match within 50 bits): dropped too.
  TrackedFrame unrelated = s.f2;
  std::mt19937 rng(1);
  for (std::size_t k = 0; k < unrelated.features.size(); ++k) {
    const Descriptor d = RandomDescriptor(rng);
    std::copy(d.begin(), d.end(), unrelated.features.descriptors.begin() + 32 * k);
  }
  ASSERT_EQ(init.Add(s.f1, 0, &ids, &message, &timings), InitStep::kReferenceSet);
  EXPECT_EQ(init.Add(unrelated, 0, &ids, &message, &timings), InitStep::kRestarted);
  EXPECT_FALSE(init.has_reference());
  EXPECT_EQ(ids.peek(), 0);  // no keyframe made
  // Restart drops a reference too (a reset).
  ASSERT_EQ(init.Add(s.f1, 0, &ids, &message, &timings), InitStep::kReferenceSet);
  init.Restart();
  EXPECT_FALSE(init.has_reference());
}

// Frame 10 as the reference, then its image again as frame 11 (a camera at rest): what the initialiser did.
InitStep AddTheSameImageAgain(const Scene& s, TwoViewInitializer* init, KeyFrameIds* ids,
                              map::InitialMapMessage* message, InitTimings* timings) {
  EXPECT_EQ(init->Add(s.f1, 0, ids, message, timings), InitStep::kReferenceSet);
  TrackedFrame again = s.f1;
  again.index = 11;
  return init->Add(again, 0, ids, message, timings);
}

TEST(TwoViewInitializer, NoSolveWhileTheCameraStandsStillAndTheReferenceStays) {
  // The same frame again: every match has moved 0 deg, so no solve is tried (it would fail on parallax). The
  // reference stays, and the next frame with real motion initialises against it.
  Scene s = MakeScene();
  TwoViewInitializer init = MakeInitializer();
  KeyFrameIds ids;
  map::InitialMapMessage message;
  InitTimings timings;
  EXPECT_EQ(AddTheSameImageAgain(s, &init, &ids, &message, &timings), InitStep::kNoMotion);
  EXPECT_FALSE(init.last_attempt().solved);
  EXPECT_GT(init.last_attempt().matches, 100);
  EXPECT_EQ(timings.solve_ms, 0.0);
  EXPECT_TRUE(init.has_reference());
  EXPECT_EQ(ids.peek(), 0);
  ASSERT_EQ(init.Add(s.f2, 0, &ids, &message, &timings), InitStep::kMapMade);
  EXPECT_EQ(init.last_solve().reference_index, 10);
}

TEST(TwoViewInitializer, AFailedSolveKeepsTheReferenceForTheNextFrame) {
  // With the stand-still gate off (ORB-SLAM's behaviour), the same frame again is solved: every match has zero
  // parallax, no reconstruction. The reference stays, and the next frame with real motion initialises against it.
  Scene s = MakeScene();
  TwoViewInitializerOptions no_gate = MakeOptions();
  no_gate.min_motion_deg = 0;
  TwoViewInitializer init = MakeInitializer(no_gate);
  KeyFrameIds ids;
  map::InitialMapMessage message;
  InitTimings timings;
  EXPECT_EQ(AddTheSameImageAgain(s, &init, &ids, &message, &timings), InitStep::kSolveFailed);
  // The same image again: no parallax, and frames.csv says why the solve failed.
  EXPECT_TRUE(init.last_attempt().solved);
  EXPECT_NE(init.last_attempt().failure, geometry::TwoViewFailure::kNone);
  EXPECT_NE(init.last_attempt().failure, geometry::TwoViewFailure::kTooFewMatches);
  EXPECT_TRUE(init.has_reference());
  EXPECT_EQ(init.reference_index(), 10);
  EXPECT_EQ(ids.peek(), 0);
  ASSERT_EQ(init.Add(s.f2, 0, &ids, &message, &timings), InitStep::kMapMade);
  EXPECT_EQ(message.kf1->frame_index, 10);
  EXPECT_EQ(message.kf2->frame_index, 12);
}

// The worker (init_worker.h) runs the same Add on its own thread: the same steps and the same map as inline, and the
// hand-over states tracking sees: idle, busy while the attempt runs, the outcome once, idle again.
InitOutcome* AwaitOutcome(InitWorker* worker) {
  for (int i = 0; i < 20000; ++i) {  // up to 20 s, far beyond an attempt's milliseconds
    if (InitOutcome* o = worker->Take()) return o;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return nullptr;
}

TEST(InitWorker, MakesTheSameMapAsTheInlineInitialiserOnItsOwnThread) {
  Scene s = MakeScene();
  TwoViewInitializer inline_init = MakeInitializer();
  KeyFrameIds inline_ids;
  map::InitialMapMessage inline_message;
  InitTimings timings;
  ASSERT_EQ(inline_init.Add(s.f1, 2, &inline_ids, &inline_message, &timings), InitStep::kReferenceSet);
  ASSERT_EQ(inline_init.Add(s.f2, 2, &inline_ids, &inline_message, &timings), InitStep::kMapMade);

  TwoViewInitializer init = MakeInitializer();
  KeyFrameIds ids;
  InitWorker worker(&init, &ids);
  ASSERT_TRUE(worker.Start(std::nullopt, nullptr).ok());
  EXPECT_TRUE(worker.idle());
  EXPECT_EQ(worker.Take(), nullptr);  // nothing submitted, nothing to take
  worker.Submit(s.f1, 2);
  EXPECT_FALSE(worker.idle());
  InitOutcome* first = AwaitOutcome(&worker);
  ASSERT_NE(first, nullptr);
  EXPECT_TRUE(worker.idle());
  EXPECT_EQ(worker.Take(), nullptr);  // taken once
  EXPECT_EQ(first->frame_index, 10);
  EXPECT_EQ(first->attempt.step, InitStep::kReferenceSet);
  EXPECT_EQ(first->attempt.reference_index, 10);

  // The worker copied the frame: what the caller does to its own frame afterwards does not reach the attempt.
  TrackedFrame f2 = s.f2;
  worker.Submit(f2, 2);
  f2.features.undistorted.assign(f2.features.undistorted.size(), Eigen::Vector2d(1, 1));
  InitOutcome* second = AwaitOutcome(&worker);
  ASSERT_NE(second, nullptr);
  EXPECT_EQ(second->frame_index, 12);
  ASSERT_EQ(second->attempt.step, InitStep::kMapMade);
  EXPECT_EQ(second->solve.reference_index, 10);
  EXPECT_EQ(second->solve.frame_index, 12);
  EXPECT_EQ(second->solve.triangulated, inline_init.last_solve().triangulated);
  const map::InitialMapMessage& m = second->message;
  EXPECT_EQ(m.map_id, 2);
  EXPECT_EQ(m.kf1->id, 0);
  EXPECT_EQ(m.kf2->id, 1);
  EXPECT_EQ(m.kf2->features.undistorted, s.f2.features.undistorted);
  EXPECT_EQ(ids.peek(), 2);
  // Seeded RANSAC on the same inputs: the same solve, bit for bit.
  ASSERT_EQ(m.points_w.size(), inline_message.points_w.size());
  for (std::size_t i = 0; i < m.points_w.size(); ++i) EXPECT_EQ(m.points_w[i], inline_message.points_w[i]) << i;
  EXPECT_EQ(m.keypoints, inline_message.keypoints);
  EXPECT_EQ(m.T_c2_w.matrix(), inline_message.T_c2_w.matrix());

  // Stop with an attempt in flight: it finishes, the thread joins, nothing is left running.
  worker.Submit(s.f1, 2);
  worker.Stop();
  worker.Stop();  // idempotent
}

}  // namespace
}  // namespace attslam::tracking
