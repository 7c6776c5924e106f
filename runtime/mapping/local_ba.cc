#include "runtime/mapping/local_ba.h"

#include <unordered_map>
#include <unordered_set>

namespace attslam::mapping {

bool BaWindow::HasWork() const {
  bool any_free = false;
  for (std::size_t c = 0; c < num_free; ++c) any_free = any_free || !keyframes[c]->fixed_forever;
  return any_free && !points.empty();
}

BaWindow LocalWindow(map::KeyFrame* kf) {
  // The unordered containers answer membership only; every order comes from kf->ordered, kf->points and the
  // points' observation vectors.
  BaWindow w;
  w.keyframes.push_back(kf);
  std::unordered_set<const map::KeyFrame*> in_window{kf};
  for (const auto& [n, weight] : kf->ordered) {
    if (n->bad || !in_window.insert(n).second) continue;
    w.keyframes.push_back(n);
  }
  w.num_free = w.keyframes.size();
  std::unordered_set<const map::MapPoint*> point_seen;
  for (std::size_t c = 0; c < w.num_free; ++c) {
    for (map::MapPoint* p : w.keyframes[c]->points) {
      if (p != nullptr && !p->bad && point_seen.insert(p).second) w.points.push_back(p);
    }
  }
  for (map::MapPoint* p : w.points) {
    for (const auto& [okf, k] : p->observations) {
      if (okf->bad || !in_window.insert(okf).second) continue;
      w.keyframes.push_back(okf);
    }
  }
  return w;
}

BaWindow InitialWindow(const map::Map& map, map::KeyFrame* kf1, map::KeyFrame* kf2) {
  BaWindow w;
  w.keyframes = {kf1, kf2};
  w.num_free = 2;
  for (const auto& p : map.points()) {
    if (!p->bad) w.points.push_back(p.get());
  }
  return w;
}

void BuildBaProblem(const BaWindow& window, const Camera& camera, const frontend::ScalePyramid& pyramid,
                    kernels::ba::Problem* problem, ObservationLinks* links) {
  problem->model = kernels::ba::CameraModel::kPinhole;
  problem->cameras.clear();
  problem->points.clear();
  problem->observations.clear();
  links->clear();
  std::unordered_map<const map::KeyFrame*, int> camera_index;  // lookup only
  for (std::size_t c = 0; c < window.keyframes.size(); ++c) {
    const map::KeyFrame* kf = window.keyframes[c];
    camera_index[kf] = static_cast<int>(c);
    kernels::ba::Camera cam;
    cam.q_c_w = kf->T_c_w.unit_quaternion();
    cam.t_c_w = kf->T_c_w.translation();
    cam.intrinsics = {camera.fx(), camera.fy(), camera.cx(), camera.cy()};
    cam.fixed = c >= window.num_free || kf->fixed_forever;
    problem->cameras.push_back(cam);
  }
  for (std::size_t j = 0; j < window.points.size(); ++j) {
    map::MapPoint* p = window.points[j];
    problem->points.push_back({p->p_w, false});
    for (const auto& [okf, k] : p->observations) {
      const auto it = camera_index.find(okf);
      if (it == camera_index.end()) continue;
      kernels::ba::Observation o;
      o.camera = it->second;
      o.point = static_cast<int>(j);
      o.uv = okf->data->features.undistorted[k];
      o.information = pyramid.inv_sigma2[okf->data->features.level(k)];
      o.weight = okf->data->weights[k];
      problem->observations.push_back(o);
      links->emplace_back(p, okf);
    }
  }
}

void WriteBack(const kernels::ba::Problem& problem, const BaWindow& window, const ObservationLinks& links,
               map::Map* map) {
  for (std::size_t c = 0; c < window.num_free; ++c) {
    if (problem.cameras[c].fixed) continue;
    window.keyframes[c]->T_c_w = SE3d(problem.cameras[c].q_c_w, problem.cameras[c].t_c_w);
  }
  for (std::size_t j = 0; j < window.points.size(); ++j) window.points[j]->p_w = problem.points[j].p_w;
  for (std::size_t o = 0; o < problem.observations.size(); ++o) {
    if (!problem.observations[o].outlier) continue;
    auto [p, kf] = links[o];
    if (p->bad) continue;
    map::Map::EraseObservation(p, kf);
    if (p->observations.size() < 2) map->ErasePoint(p);
  }
}

WindowBundleAdjuster::WindowBundleAdjuster(const Camera& camera, const frontend::ScalePyramid& pyramid)
    : camera_(camera), pyramid_(pyramid) {}

void WindowBundleAdjuster::Build(const BaWindow& window) {
  BuildBaProblem(window, camera_, pyramid_, &problem_, &links_);
}

Result<kernels::ba::LocalBaSummary> WindowBundleAdjuster::Solve(const kernels::ba::LocalBaOptions& options,
                                                                const std::atomic<bool>* interrupt) {
  return adjuster_.RunLocalBundleAdjustment(options, &problem_, interrupt);
}

}  // namespace attslam::mapping
