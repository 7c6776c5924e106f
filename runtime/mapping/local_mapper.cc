#include "runtime/mapping/local_mapper.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "runtime/core/stopwatch.h"
#include "runtime/geometry/triangulation.h"

namespace attslam::mapping {

namespace {

constexpr double kChi2Mono = 5.991;  // 2 DoF, 95 %

}  // namespace

Status LocalMapperOptions::Validate() const {
  if (triangulation_neighbours < 1 || fusion_neighbours < 1 || fusion_second_neighbours < 0) {
    return Status::InvalidArgument("mapping neighbour counts: expected >= 1");
  }
  if (!(redundancy_ratio > 0 && redundancy_ratio <= 1)) {
    return Status::InvalidArgument("mapping.redundancy_ratio: expected in (0, 1]");
  }
  if (initial_ba_iterations < 1) return Status::InvalidArgument("mapping.initial_ba_iterations: expected >= 1");
  return local_ba.Validate();
}

LocalMapper::LocalMapper(const LocalMapperOptions& options, const Camera& camera,
                         const frontend::ScalePyramid& pyramid, kernels::Isa isa, PublishFn publish,
                         pipeline::InterruptFlag* ba_interrupt)
    : options_(options),
      camera_(camera),
      K_(camera.K()),
      K_inv_(camera.K().inverse()),
      pyramid_(pyramid),
      matcher_(kernels::orb::SelectHammingKernels(isa)),
      publish_(std::move(publish)),
      ba_interrupt_(ba_interrupt) {}

LocalMapper::~LocalMapper() = default;

void LocalMapper::Process(map::MappingMessage message, bool more_pending) {
  const SteadyClock::time_point t0 = SteadyClock::now();
  if (auto* init = std::get_if<map::InitialMapMessage>(&message)) {
    CreateInitialMap(*init);
  } else if (auto* kf = std::get_if<map::NewKeyFrameMessage>(&message)) {
    InsertKeyFrame(*kf, more_pending);
  } else if (auto* reset = std::get_if<map::ResetMessage>(&message)) {
    StartMap(reset->new_map_id);
  }
  stats_.total_ms += MsSince(t0);
}

void LocalMapper::StartMap(int map_id) {
  if (map_ && map_->map_id() == map_id) {
    if (map_->keyframes().empty()) return;
  }
  if (map_ && !map_->keyframes().empty()) finished_maps_.push_back(std::move(map_));
  map_ = std::make_unique<map::Map>(map_id);
  recent_points_.clear();
}

void LocalMapper::UpdateDescriptor(map::MapPoint* point) {
  if (point->bad || point->observations.empty()) return;
  descriptor_rows_.clear();
  for (const auto& [kf, i] : point->observations) descriptor_rows_.push_back(kf->data->features.descriptor(i));
  const int best = matching::MostDistinctiveDescriptor(matcher_, descriptor_rows_, &descriptor_scratch_);
  std::copy_n(descriptor_rows_[best], 32, point->descriptor.begin());
}

double LocalMapper::MedianDepth(const map::KeyFrame* kf) const {
  std::vector<double> depths;
  depths.reserve(kf->points.size());
  const Eigen::Matrix3d R = kf->T_c_w.rotation();
  const Eigen::Vector3d t = kf->T_c_w.translation();
  for (const map::MapPoint* p : kf->points) {
    if (p != nullptr && !p->bad) depths.push_back((R * p->p_w + t).z());
  }
  if (depths.empty()) return -1.0;
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  return depths[depths.size() / 2];
}

void LocalMapper::CreateInitialMap(map::InitialMapMessage& message) {
  StartMap(message.map_id);
  if (!map_->keyframes().empty()) {  // an earlier attempt on this map id failed: start it afresh
    map_ = std::make_unique<map::Map>(message.map_id);
    recent_points_.clear();
  }
  ++stats_.initial_maps;
  map::KeyFrame* kf1 = map_->AddKeyFrame(message.kf1, SE3d());
  map::KeyFrame* kf2 = map_->AddKeyFrame(message.kf2, message.T_c2_w);
  for (std::size_t i = 0; i < message.points_w.size(); ++i) {
    map::MapPoint* p = map_->AddPoint(message.points_w[i], kf2);
    map::Map::AddObservation(p, kf1, message.keypoints[i].first);
    map::Map::AddObservation(p, kf2, message.keypoints[i].second);
    UpdateDescriptor(p);
    map::Map::UpdatePointGeometry(p, pyramid_);
  }
  map::Map::UpdateConnections(kf1);
  map::Map::UpdateConnections(kf2);

  // Full BA of the two views (ORB-SLAM: 20 iterations, Huber), keyframe 1 fixed as the gauge.
  problem_ = kernels::ba::Problem();
  auto add_camera = [&](const map::KeyFrame* kf, bool fixed) {
    kernels::ba::Camera c;
    c.q_c_w = kf->T_c_w.unit_quaternion();
    c.t_c_w = kf->T_c_w.translation();
    c.intrinsics = {camera_.fx(), camera_.fy(), camera_.cx(), camera_.cy()};
    c.fixed = fixed;
    problem_.cameras.push_back(c);
  };
  add_camera(kf1, true);
  add_camera(kf2, false);
  std::vector<map::MapPoint*> points;
  for (const auto& p : map_->points()) {
    if (p->bad) continue;
    const int index = static_cast<int>(problem_.points.size());
    problem_.points.push_back({p->p_w, false});
    points.push_back(p.get());
    for (const auto& [kf, k] : p->observations) {
      kernels::ba::Observation o;
      o.camera = kf == kf1 ? 0 : 1;
      o.point = index;
      o.uv = kf->data->features.undistorted[k];
      o.information = pyramid_.inv_sigma2[kf->data->features.level(k)];
      o.weight = kf->data->weights[k];
      problem_.observations.push_back(o);
    }
  }
  kernels::ba::SolverOptions solver = options_.local_ba.solver;
  solver.max_iterations = options_.initial_ba_iterations;
  solver.huber_delta = options_.local_ba.huber_delta;
  const SteadyClock::time_point tb = SteadyClock::now();
  const Result<kernels::ba::SolverSummary> summary = bundle_adjuster_.Solve(solver, &problem_);
  stats_.ba_ms += MsSince(tb);
  if (summary.ok()) {
    kernels::ba::ClassifyOutliers(options_.local_ba.chi2_threshold, &problem_);
    kf2->T_c_w = SE3d(problem_.cameras[1].q_c_w, problem_.cameras[1].t_c_w);
    for (std::size_t j = 0; j < points.size(); ++j) points[j]->p_w = problem_.points[j].p_w;
    for (const kernels::ba::Observation& o : problem_.observations) {
      if (!o.outlier) continue;
      map::MapPoint* p = points[o.point];
      if (p->bad) continue;
      map::Map::EraseObservation(p, o.camera == 0 ? kf1 : kf2);
      if (p->observations.size() < 2) map_->ErasePoint(p);
    }
  }
  const double median_depth = MedianDepth(kf1);
  const int tracked = kf2->NumPointsWithObservations(1);
  if (!summary.ok() || median_depth <= 0 || tracked < options_.initial_min_points) {
    ++stats_.failed_initial_maps;
    map_ = std::make_unique<map::Map>(message.map_id);
    PublishEmpty(message.map_id);
    return;
  }
  // Scale: the median depth of keyframe 1 becomes 1 (the monocular scale is arbitrary; this fixes it).
  const double inv_median = 1.0 / median_depth;
  kf2->T_c_w.translation() *= inv_median;
  for (map::MapPoint* p : points) {
    if (p->bad) continue;
    p->p_w *= inv_median;
  }
  for (map::MapPoint* p : points) map::Map::UpdatePointGeometry(p, pyramid_);
  map::Map::UpdateConnections(kf1);
  map::Map::UpdateConnections(kf2);
  stats_.keyframes_inserted += 2;
  stats_.points_created += map_->NumGoodPoints();
  Publish(kf2);
}

void LocalMapper::InsertKeyFrame(map::NewKeyFrameMessage& message, bool more_pending) {
  if (!map_ || map_->map_id() != message.map_id || map_->keyframes().empty()) return;  // for a map given up
  map::KeyFrame* kf = ProcessNewKeyFrame(message);
  CullRecentPoints(kf);
  CreateNewPoints(kf);
  if (!more_pending) {
    FuseWithNeighbours(kf);
    if (ba_interrupt_ != nullptr) ba_interrupt_->Clear();
    LocalBundleAdjustment(kf);
    if (options_.cull_keyframes) CullKeyFrames(kf);
  }
  Publish(kf);
}

map::KeyFrame* LocalMapper::ProcessNewKeyFrame(map::NewKeyFrameMessage& message) {
  map::KeyFrame* kf = map_->AddKeyFrame(message.data, message.T_c_w);
  ++stats_.keyframes_inserted;
  for (const map::PointVisibility& v : message.visibility) {
    map::MapPoint* p = map_->point(v.id);
    if (p == nullptr || p->bad) continue;
    p->visible += v.visible;
    p->found += v.found;
  }
  for (std::size_t i = 0; i < message.point_ids.size(); ++i) {
    if (message.point_ids[i] == map::kNoId) continue;
    map::MapPoint* p = map_->point(message.point_ids[i]);
    if (p == nullptr || p->bad || p->ObservationIndex(kf) >= 0) continue;
    map::Map::AddObservation(p, kf, static_cast<int>(i));
    map::Map::UpdatePointGeometry(p, pyramid_);
    UpdateDescriptor(p);
  }
  map::Map::UpdateConnections(kf);
  return kf;
}

void LocalMapper::CullRecentPoints(const map::KeyFrame* kf) {
  const map::KeyFrameId current = kf->id();
  // "Two keyframes later" in ids: tracking numbers its keyframes consecutively.
  std::size_t keep = 0;
  for (map::MapPoint* p : recent_points_) {
    bool drop_from_list = false;
    if (p->bad) {
      drop_from_list = true;
    } else if (p->FoundRatio() < 0.25) {
      map_->ErasePoint(p);
      ++stats_.points_culled;
      drop_from_list = true;
    } else if (current - p->first_keyframe >= 2 && p->observations.size() <= 2) {
      map_->ErasePoint(p);
      ++stats_.points_culled;
      drop_from_list = true;
    } else if (current - p->first_keyframe >= 3) {
      drop_from_list = true;  // survived its probation
    }
    if (!drop_from_list) recent_points_[keep++] = p;
  }
  recent_points_.resize(keep);
}

}  // namespace attslam::mapping

namespace attslam::mapping {

void LocalMapper::CreateNewPoints(map::KeyFrame* kf1) {
  const std::vector<map::KeyFrame*> neighbours = kf1->BestCovisible(options_.triangulation_neighbours);
  const frontend::FrameFeatures& f1 = kf1->data->features;
  const SE3d& T1 = kf1->T_c_w;
  const Eigen::Matrix3d R1 = T1.rotation();
  const Eigen::Vector3d O1 = kf1->center();
  const Matrix34d P1 = T1.matrix3x4();
  use1_.resize(f1.size());
  for (std::size_t i = 0; i < f1.size(); ++i) use1_[i] = kf1->points[i] == nullptr;
  for (map::KeyFrame* kf2 : neighbours) {
    const Eigen::Vector3d O2 = kf2->center();
    const double baseline = (O2 - O1).norm();
    const double median_depth = MedianDepth(kf2);
    if (median_depth <= 0 || baseline / median_depth < 0.01) continue;  // too little parallax to triangulate
    const frontend::FrameFeatures& f2 = kf2->data->features;
    const SE3d& T2 = kf2->T_c_w;
    const Eigen::Matrix3d F21 = geometry::FundamentalFromPoses(T1, T2, K_, K_);
    // The epipole in image 2: where camera 1's centre projects.
    const Eigen::Vector3d c1_in_2 = T2 * O1;
    Eigen::Vector2d epipole;
    const bool has_epipole = c1_in_2.z() > 0;
    if (has_epipole) epipole = (K_ * (c1_in_2 / c1_in_2.z())).head<2>();
    use2_.resize(f2.size());
    for (std::size_t i = 0; i < f2.size(); ++i) use2_[i] = kf2->points[i] == nullptr;
    pairs_.clear();
    matcher_.SearchForTriangulation(f1, f2, F21, has_epipole ? &epipole : nullptr, pyramid_, use1_, use2_, &pairs_);

    const Eigen::Matrix3d R2 = T2.rotation();
    const Matrix34d P2 = T2.matrix3x4();
    for (const auto& [i1, i2] : pairs_) {
      if (!use1_[i1]) continue;  // got a point from an earlier neighbour
      const Eigen::Vector2d& u1 = f1.undistorted[i1];
      const Eigen::Vector2d& u2 = f2.undistorted[i2];
      const Eigen::Vector3d xn1 = K_inv_ * u1.homogeneous();
      const Eigen::Vector3d xn2 = K_inv_ * u2.homogeneous();
      const Eigen::Vector3d ray1 = R1.transpose() * xn1;
      const Eigen::Vector3d ray2 = R2.transpose() * xn2;
      const double cos_parallax = ray1.dot(ray2) / (ray1.norm() * ray2.norm());
      if (!(cos_parallax > 0 && cos_parallax < 0.9998)) continue;  // ORB-SLAM's monocular parallax gate
      Eigen::Vector3d X;
      if (!geometry::TriangulateDlt(P1, P2, xn1.head<2>(), xn2.head<2>(), &X)) continue;
      const Eigen::Vector3d p1 = T1 * X, p2 = T2 * X;
      if (p1.z() <= 0 || p2.z() <= 0) continue;
      const int l1 = f1.level(i1), l2 = f2.level(i2);
      auto reprojection_ok = [&](const Eigen::Vector3d& p, const Eigen::Vector2d& u, int level) {
        const Eigen::Vector2d proj(camera_.fx() * p.x() / p.z() + camera_.cx(), camera_.fy() * p.y() / p.z() + camera_.cy());
        return (proj - u).squaredNorm() <= kChi2Mono * pyramid_.sigma2[level];
      };
      if (!reprojection_ok(p1, u1, l1) || !reprojection_ok(p2, u2, l2)) continue;
      // Scale consistency: the distance ratio must agree with the octave ratio within 1.5 x the scale factor.
      const double dist1 = (X - O1).norm(), dist2 = (X - O2).norm();
      if (dist1 == 0 || dist2 == 0) continue;
      const double ratio_dist = dist2 / dist1;
      const double ratio_octave = pyramid_.scale[l1] / pyramid_.scale[l2];
      const double ratio_factor = 1.5 * pyramid_.scale_factor;
      if (ratio_dist * ratio_factor < ratio_octave || ratio_dist > ratio_octave * ratio_factor) continue;

      map::MapPoint* p = map_->AddPoint(X, kf1);
      map::Map::AddObservation(p, kf1, i1);
      map::Map::AddObservation(p, kf2, i2);
      UpdateDescriptor(p);
      map::Map::UpdatePointGeometry(p, pyramid_);
      use1_[i1] = 0;
      use2_[i2] = 0;
      recent_points_.push_back(p);
      ++stats_.points_created;
    }
  }
}

int LocalMapper::Fuse(map::KeyFrame* target, const std::vector<map::MapPoint*>& points) {
  const SE3d& T = target->T_c_w;
  const Eigen::Vector3d O = target->center();
  fuse_candidates_.clear();
  fuse_points_.clear();
  for (map::MapPoint* p : points) {
    if (p == nullptr || p->bad || p->ObservationIndex(target) >= 0) continue;
    const Eigen::Vector3d p_c = T * p->p_w;
    if (p_c.z() <= 0) continue;
    const Eigen::Vector2d uv(camera_.fx() * p_c.x() / p_c.z() + camera_.cx(),
                             camera_.fy() * p_c.y() / p_c.z() + camera_.cy());
    const ImageBounds& b = target->data->features.grid.bounds;
    if (uv.x() < b.min_x || uv.x() >= b.max_x || uv.y() < b.min_y || uv.y() >= b.max_y) continue;
    const Eigen::Vector3d ray = p->p_w - O;
    const double distance = ray.norm();
    if (distance < 0.8 * p->min_distance || distance > 1.2 * p->max_distance) continue;
    if (ray.dot(p->normal) < 0.5 * distance) continue;
    const int level = pyramid_.PredictLevel(distance, p->max_distance);
    matching::FuseCandidate c;
    c.p_c = p_c;
    c.uv = uv;
    c.radius = 3.0 * pyramid_.scale[level];
    c.predicted_level = level;
    c.descriptor = p->descriptor.data();
    fuse_candidates_.push_back(c);
    fuse_points_.push_back(p);
  }
  matcher_.FuseSearch(target->data->features, pyramid_, fuse_candidates_, &fuse_best_);
  int fused = 0;
  for (std::size_t c = 0; c < fuse_points_.size(); ++c) {
    const int k = fuse_best_[c];
    map::MapPoint* p = fuse_points_[c];
    if (k < 0 || p->bad || p->ObservationIndex(target) >= 0) continue;
    map::MapPoint* existing = target->points[k];
    if (existing != nullptr && !existing->bad) {
      map_->Merge(existing, p);
    } else {
      map::Map::AddObservation(p, target, k);
    }
    ++fused;
  }
  return fused;
}

void LocalMapper::FuseWithNeighbours(map::KeyFrame* kf) {
  std::vector<map::KeyFrame*> targets;
  std::unordered_set<map::KeyFrame*> seen{kf};
  for (map::KeyFrame* n : kf->BestCovisible(options_.fusion_neighbours)) {
    if (n->bad || !seen.insert(n).second) continue;
    targets.push_back(n);
  }
  const std::size_t first = targets.size();
  for (std::size_t i = 0; i < first; ++i) {
    for (map::KeyFrame* n2 : targets[i]->BestCovisible(options_.fusion_second_neighbours)) {
      if (n2->bad || !seen.insert(n2).second) continue;
      targets.push_back(n2);
    }
  }
  // kf's points into the targets, then the targets' points into kf.
  std::vector<map::MapPoint*> points = kf->points;
  for (map::KeyFrame* t : targets) stats_.points_fused += Fuse(t, points);
  std::vector<map::MapPoint*> theirs;
  std::unordered_set<map::MapPoint*> unique;
  for (map::KeyFrame* t : targets) {
    for (map::MapPoint* p : t->points) {
      if (p != nullptr && !p->bad && unique.insert(p).second) theirs.push_back(p);
    }
  }
  stats_.points_fused += Fuse(kf, theirs);
  for (map::MapPoint* p : kf->points) {
    if (p == nullptr || p->bad) continue;
    UpdateDescriptor(p);
    map::Map::UpdatePointGeometry(p, pyramid_);
  }
  map::Map::UpdateConnections(kf);
}

}  // namespace attslam::mapping

namespace attslam::mapping {

void LocalMapper::LocalBundleAdjustment(map::KeyFrame* kf) {
  // The window: kf and its covisible keyframes are free; every other keyframe seeing their points is fixed.
  std::vector<map::KeyFrame*> cameras{kf};
  std::unordered_map<const map::KeyFrame*, int> camera_index{{kf, 0}};
  for (const auto& [n, w] : kf->ordered) {
    if (n->bad || camera_index.count(n)) continue;
    camera_index[n] = static_cast<int>(cameras.size());
    cameras.push_back(n);
  }
  const std::size_t num_free = cameras.size();
  std::vector<map::MapPoint*> points;
  std::unordered_set<const map::MapPoint*> point_seen;
  for (std::size_t c = 0; c < num_free; ++c) {
    for (map::MapPoint* p : cameras[c]->points) {
      if (p != nullptr && !p->bad && point_seen.insert(p).second) points.push_back(p);
    }
  }
  for (map::MapPoint* p : points) {
    for (const auto& [okf, k] : p->observations) {
      if (okf->bad || camera_index.count(okf)) continue;
      camera_index[okf] = static_cast<int>(cameras.size());
      cameras.push_back(okf);
    }
  }
  problem_.model = kernels::ba::CameraModel::kPinhole;
  problem_.cameras.clear();
  problem_.points.clear();
  problem_.observations.clear();
  bool any_free = false;
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    kernels::ba::Camera cam;
    cam.q_c_w = cameras[c]->T_c_w.unit_quaternion();
    cam.t_c_w = cameras[c]->T_c_w.translation();
    cam.intrinsics = {camera_.fx(), camera_.fy(), camera_.cx(), camera_.cy()};
    cam.fixed = c >= num_free || cameras[c]->fixed_forever;
    any_free = any_free || !cam.fixed;
    problem_.cameras.push_back(cam);
  }
  if (!any_free || points.empty()) return;
  // Observation o of the problem is (point, keyframe) pair obs_links[o], for writing outliers back.
  std::vector<std::pair<map::MapPoint*, map::KeyFrame*>> obs_links;
  for (std::size_t j = 0; j < points.size(); ++j) {
    problem_.points.push_back({points[j]->p_w, false});
    for (const auto& [okf, k] : points[j]->observations) {
      const auto it = camera_index.find(okf);
      if (it == camera_index.end()) continue;
      kernels::ba::Observation o;
      o.camera = it->second;
      o.point = static_cast<int>(j);
      o.uv = okf->data->features.undistorted[k];
      o.information = pyramid_.inv_sigma2[okf->data->features.level(k)];
      o.weight = okf->data->weights[k];
      problem_.observations.push_back(o);
      obs_links.emplace_back(points[j], okf);
    }
  }

  // ORB-SLAM's schedule, run stage by stage so tracking can interrupt between them.
  const SteadyClock::time_point tb = SteadyClock::now();
  kernels::ba::SolverOptions first = options_.local_ba.solver;
  first.max_iterations = options_.local_ba.first_iterations;
  first.huber_delta = options_.local_ba.huber_delta;
  Result<kernels::ba::SolverSummary> s1 = bundle_adjuster_.Solve(first, &problem_);
  ++stats_.local_ba_runs;
  if (!s1.ok()) {
    stats_.ba_ms += MsSince(tb);
    return;
  }
  kernels::ba::ClassifyOutliers(options_.local_ba.chi2_threshold, &problem_);
  if (ba_interrupt_ != nullptr && ba_interrupt_->raised()) {
    ++stats_.local_ba_interrupted;
  } else {
    kernels::ba::SolverOptions second = options_.local_ba.solver;
    second.max_iterations = options_.local_ba.second_iterations;
    second.huber_delta = 0.0;
    (void)bundle_adjuster_.Solve(second, &problem_);  // a failure keeps the first stage's estimate
    kernels::ba::ClassifyOutliers(options_.local_ba.chi2_threshold, &problem_);
  }
  stats_.ba_ms += MsSince(tb);

  for (std::size_t c = 0; c < num_free; ++c) {
    if (problem_.cameras[c].fixed) continue;
    cameras[c]->T_c_w = SE3d(problem_.cameras[c].q_c_w, problem_.cameras[c].t_c_w);
  }
  for (std::size_t j = 0; j < points.size(); ++j) points[j]->p_w = problem_.points[j].p_w;
  for (std::size_t o = 0; o < problem_.observations.size(); ++o) {
    if (!problem_.observations[o].outlier) continue;
    auto [p, okf] = obs_links[o];
    if (p->bad) continue;
    map::Map::EraseObservation(p, okf);
    if (p->observations.size() < 2) map_->ErasePoint(p);
  }
  for (map::MapPoint* p : points) map::Map::UpdatePointGeometry(p, pyramid_);
}

void LocalMapper::CullKeyFrames(map::KeyFrame* kf) {
  constexpr int kMinObservers = 3;
  for (map::KeyFrame* candidate : kf->BestCovisible(-1)) {
    if (candidate->bad || candidate->fixed_forever || candidate == kf) continue;
    int points = 0, redundant = 0;
    for (std::size_t i = 0; i < candidate->points.size(); ++i) {
      const map::MapPoint* p = candidate->points[i];
      if (p == nullptr || p->bad) continue;
      ++points;
      if (static_cast<int>(p->observations.size()) <= kMinObservers) continue;
      const int level = candidate->data->features.level(i);
      int observers = 0;
      for (const auto& [other, k] : p->observations) {
        if (other == candidate) continue;
        if (other->data->features.level(k) <= level + 1) ++observers;
        if (observers >= kMinObservers) break;
      }
      if (observers >= kMinObservers) ++redundant;
    }
    if (points > 0 && redundant > options_.redundancy_ratio * points) {
      map_->EraseKeyFrame(candidate);
      ++stats_.keyframes_culled;
    }
  }
}

void LocalMapper::Publish(const map::KeyFrame* newest) {
  publish_(map::BuildLocalMapSnapshot(*map_, newest, ++version_, options_.snapshot));
}

void LocalMapper::PublishEmpty(int map_id) {
  auto snap = std::make_shared<map::LocalMapSnapshot>();
  snap->version = ++version_;
  snap->map_id = map_id;
  publish_(std::move(snap));
}

std::vector<KeyFrameRecord> LocalMapper::KeyFrames() const {
  std::vector<KeyFrameRecord> out;
  auto add = [&](const map::Map& m) {
    for (const auto& kf : m.keyframes()) {
      out.push_back({m.map_id(), kf->id(), kf->data->frame_index, kf->data->stamp, kf->T_c_w, kf->bad});
    }
  };
  for (const auto& m : finished_maps_) add(*m);
  if (map_) add(*map_);
  return out;
}

}  // namespace attslam::mapping
