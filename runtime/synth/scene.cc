#include "runtime/synth/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

namespace attslam::synth {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

double DistanceToBox(const Eigen::Vector3d& p, const Box& b) {
  const Eigen::Vector3d d = (b.min - p).cwiseMax(p - b.max).cwiseMax(0.0);
  return d.norm();
}

double DistanceToPillar(const Eigen::Vector3d& p, const Pillar& c) {
  const double radial = std::max(0.0, (p.head<2>() - c.center).norm() - c.radius);
  const double vertical = std::max({0.0, c.z_min - p.z(), p.z() - c.z_max});
  return std::hypot(radial, vertical);
}

// Texture coordinates of a point on an axis-aligned face with normal along `axis`: the two other coordinates.
inline void FaceUv(int axis, const Eigen::Vector3f& p, const SurfaceStyle& s, float* u, float* v) {
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;
  // Keep "up" (z) as v on walls so textures stand upright.
  const float pu = axis == 2 ? p.x() : (a == 2 ? p[b] : p[a]);
  const float pv = axis == 2 ? p.y() : p.z();
  *u = pu * s.texels_per_m + s.offset_u;
  *v = pv * s.texels_per_m + s.offset_v;
}

SurfaceStyle RandomStyle(std::mt19937_64& rng, int textures, float texels_per_m) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  SurfaceStyle s;
  s.texture = static_cast<int>(rng() % static_cast<std::uint64_t>(textures));
  s.texels_per_m = texels_per_m * (0.75f + 0.5f * unit(rng));
  s.offset_u = unit(rng) * 4096.0f;
  s.offset_v = unit(rng) * 4096.0f;
  s.gain = 0.75f + 0.35f * unit(rng);
  return s;
}

}  // namespace

Status SceneOptions::Validate() const {
  if (!(wall_margin_m > clearance_m)) return Status::InvalidArgument("scene.wall_margin_m: must exceed clearance_m");
  if (!(floor_margin_m > 0) || !(ceiling_margin_m > 0)) {
    return Status::InvalidArgument("scene.floor_margin_m / ceiling_margin_m: must be > 0");
  }
  if (!(clearance_m > 0)) return Status::InvalidArgument("scene.clearance_m: must be > 0");
  if (!(obstacles_per_m2 >= 0) || max_obstacles < 0) {
    return Status::InvalidArgument("scene.obstacles_per_m2 / max_obstacles: must be >= 0");
  }
  return Status::Ok();
}

Result<Scene> Scene::FromParts(const Box& room, std::vector<Box> boxes, std::vector<Pillar> pillars,
                               std::vector<Target> targets, std::vector<MipTexture> textures) {
  if (textures.empty()) return Status::InvalidArgument("scene: no texture");
  if (!((room.max - room.min).array() > 0).all()) return Status::InvalidArgument("scene: room has no volume");
  const int n = static_cast<int>(textures.size());
  auto check_style = [n](const SurfaceStyle& s, const std::string& what) -> Status {
    if (s.texture < 0 || s.texture >= n) return Status::InvalidArgument(what + ": texture index out of range");
    return Status::Ok();
  };
  for (std::size_t i = 0; i < boxes.size(); ++i) ATTSLAM_RETURN_IF_ERROR(check_style(boxes[i].style, "box " + std::to_string(i)));
  for (std::size_t i = 0; i < pillars.size(); ++i) {
    ATTSLAM_RETURN_IF_ERROR(check_style(pillars[i].style, "pillar " + std::to_string(i)));
  }
  for (std::size_t i = 0; i < targets.size(); ++i) {
    ATTSLAM_RETURN_IF_ERROR(check_style(targets[i].style, "target " + std::to_string(i)));
  }
  Scene scene;
  scene.room_ = room;
  scene.boxes_ = std::move(boxes);
  scene.pillars_ = std::move(pillars);
  scene.targets_ = std::move(targets);
  scene.textures_ = std::move(textures);
  // Room faces: floors and ceilings a little darker than walls, as under ceiling lights.
  const float gains[6] = {1.0f, 0.93f, 0.88f, 0.97f, 0.95f, 0.88f};
  for (int f = 0; f < 6; ++f) {
    scene.room_faces_[f] = room.style;
    scene.room_faces_[f].gain = room.style.gain * gains[f];
    scene.room_faces_[f].offset_u += 977.0f * f;
    scene.room_faces_[f].offset_v += 613.0f * f;
  }
  scene.BuildLocal();
  return scene;
}

void Scene::BuildLocal() {
  center_ = 0.5 * (room_.min + room_.max);
  room_local_ = {ToLocal(room_.min), ToLocal(room_.max), room_.style};
  boxes_local_.clear();
  for (const Box& b : boxes_) boxes_local_.push_back({ToLocal(b.min), ToLocal(b.max), b.style});
  pillars_local_.clear();
  for (const Pillar& c : pillars_) {
    pillars_local_.push_back({static_cast<float>(c.center.x() - center_.x()), static_cast<float>(c.center.y() - center_.y()),
                              static_cast<float>(c.radius), static_cast<float>(c.z_min - center_.z()),
                              static_cast<float>(c.z_max - center_.z()), c.style});
  }
  targets_local_.clear();
  for (const Target& t : targets_) {
    const Eigen::Vector3f u = t.axis_u.normalized().cast<float>(), v = t.axis_v.normalized().cast<float>();
    targets_local_.push_back({ToLocal(t.origin), u, v, u.cross(v).normalized(), static_cast<float>(t.size_u),
                              static_cast<float>(t.size_v), t.style});
  }
}

Result<Scene> Scene::BuildRoom(const std::vector<Eigen::Vector3d>& camera_positions, std::vector<MipTexture> textures,
                               const SceneOptions& options) {
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  if (camera_positions.empty()) return Status::InvalidArgument("scene: no camera position");
  if (textures.empty()) return Status::InvalidArgument("scene: no texture");
  Eigen::Vector3d lo = camera_positions.front(), hi = lo;
  for (const auto& p : camera_positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int n_tex = static_cast<int>(textures.size());
  Box room;
  room.min = lo - Eigen::Vector3d(options.wall_margin_m, options.wall_margin_m, options.floor_margin_m);
  room.max = hi + Eigen::Vector3d(options.wall_margin_m, options.wall_margin_m, options.ceiling_margin_m);
  // Walls span metres: tile them at ~160 texels/m so their structure survives at 5-15 m distance.
  room.style = RandomStyle(rng, n_tex, 160.0f);
  room.style.gain = 1.0f;

  const Eigen::Vector3d extent = room.max - room.min;
  const double floor_area = extent.x() * extent.y();
  const int wanted = std::min(options.max_obstacles, static_cast<int>(std::lround(floor_area * options.obstacles_per_m2)));
  std::vector<Box> boxes;
  std::vector<Pillar> pillars;
  auto clear_of_path = [&](auto distance_fn) {
    for (const auto& p : camera_positions) {
      if (distance_fn(p) < options.clearance_m) return false;
    }
    return true;
  };
  for (int attempt = 0; attempt < 50 * wanted && static_cast<int>(boxes.size() + pillars.size()) < wanted; ++attempt) {
    const double x = room.min.x() + 0.3 + unit(rng) * (extent.x() - 0.6);
    const double y = room.min.y() + 0.3 + unit(rng) * (extent.y() - 0.6);
    if (unit(rng) < 0.7) {
      Box b;
      const double sx = 0.3 + 1.2 * unit(rng), sy = 0.3 + 1.2 * unit(rng), sz = 0.3 + 1.8 * unit(rng);
      b.min = Eigen::Vector3d(x - sx / 2, y - sy / 2, room.min.z());
      b.max = Eigen::Vector3d(x + sx / 2, y + sy / 2, std::min(room.max.z() - 0.2, room.min.z() + sz));
      b.style = RandomStyle(rng, n_tex, 320.0f);
      if (!clear_of_path([&](const Eigen::Vector3d& p) { return DistanceToBox(p, b); })) continue;
      bool overlaps = false;
      for (const Box& o : boxes) overlaps |= ((b.min.array() < o.max.array()).all() && (o.min.array() < b.max.array()).all());
      if (overlaps) continue;
      boxes.push_back(b);
    } else {
      Pillar c;
      c.center = Eigen::Vector2d(x, y);
      c.radius = 0.12 + 0.25 * unit(rng);
      c.z_min = room.min.z();
      c.z_max = room.max.z();
      c.style = RandomStyle(rng, n_tex, 320.0f);
      if (!clear_of_path([&](const Eigen::Vector3d& p) { return DistanceToPillar(p, c); })) continue;
      pillars.push_back(c);
    }
  }
  ATTSLAM_ASSIGN_OR_RETURN(Scene scene, FromParts(room, std::move(boxes), std::move(pillars), {}, std::move(textures)));
  // Each wall its own photograph or pattern, as rooms have different walls.
  for (int f = 0; f < 6; ++f) scene.room_faces_[f].texture = (room.style.texture + f) % n_tex;
  ATTSLAM_RETURN_IF_ERROR(scene.CheckClearance(camera_positions, options.clearance_m));
  return scene;
}

Status Scene::CheckClearance(const std::vector<Eigen::Vector3d>& camera_positions, double clearance) const {
  auto fmt = [](const Eigen::Vector3d& p) {
    std::ostringstream os;
    os.precision(3);
    os << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
    return os.str();
  };
  for (std::size_t i = 0; i < camera_positions.size(); ++i) {
    const Eigen::Vector3d& p = camera_positions[i];
    const std::string where = "camera position " + std::to_string(i) + " " + fmt(p);
    if (((p - room_.min).array() < clearance).any() || ((room_.max - p).array() < clearance).any()) {
      return Status::InvalidArgument(where + " leaves the room " + fmt(room_.min) + "-" + fmt(room_.max) +
                                     " or comes within " + std::to_string(clearance) + " m of its walls");
    }
    for (std::size_t b = 0; b < boxes_.size(); ++b) {
      if (DistanceToBox(p, boxes_[b]) < clearance) {
        return Status::InvalidArgument(where + " passes through or within " + std::to_string(clearance) +
                                       " m of box " + std::to_string(b) + " " + fmt(boxes_[b].min) + "-" +
                                       fmt(boxes_[b].max));
      }
    }
    for (std::size_t c = 0; c < pillars_.size(); ++c) {
      if (DistanceToPillar(p, pillars_[c]) < clearance) {
        return Status::InvalidArgument(where + " passes through or within " + std::to_string(clearance) +
                                       " m of pillar " + std::to_string(c));
      }
    }
  }
  return Status::Ok();
}

void Scene::AllCandidates(Candidates* out) const {
  out->boxes.resize(boxes_local_.size());
  out->pillars.resize(pillars_local_.size());
  out->targets.resize(targets_local_.size());
  for (std::size_t i = 0; i < boxes_local_.size(); ++i) out->boxes[i] = static_cast<int>(i);
  for (std::size_t i = 0; i < pillars_local_.size(); ++i) out->pillars[i] = static_cast<int>(i);
  for (std::size_t i = 0; i < targets_local_.size(); ++i) out->targets[i] = static_cast<int>(i);
}

void Scene::Cull(const Eigen::Vector3f& o, const Eigen::Vector3f corners[4], Candidates* out) const {
  // Side planes through the apex, normals pointing into the pyramid. An object is outside a plane when its
  // support (the largest n . (x - o) over the object) is negative; it is kept unless outside some plane.
  Eigen::Vector3f n[4];
  const Eigen::Vector3f mid = corners[0] + corners[1] + corners[2] + corners[3];
  for (int i = 0; i < 4; ++i) {
    n[i] = corners[i].cross(corners[(i + 1) % 4]);
    if (n[i].dot(mid) < 0) n[i] = -n[i];
  }
  auto keep = [&](auto support) {
    for (const Eigen::Vector3f& ni : n) {
      if (support(ni) < 0) return false;
    }
    return true;
  };
  out->boxes.clear();
  out->pillars.clear();
  out->targets.clear();
  for (std::size_t i = 0; i < boxes_local_.size(); ++i) {
    const LocalBox& b = boxes_local_[i];
    const Eigen::Vector3f c = 0.5f * (b.min + b.max) - o, h = 0.5f * (b.max - b.min);
    if (keep([&](const Eigen::Vector3f& ni) { return ni.dot(c) + ni.cwiseAbs().dot(h); })) {
      out->boxes.push_back(static_cast<int>(i));
    }
  }
  for (std::size_t i = 0; i < pillars_local_.size(); ++i) {
    const LocalPillar& p = pillars_local_[i];
    const Eigen::Vector3f c = Eigen::Vector3f(p.cx, p.cy, 0.5f * (p.z0 + p.z1)) - o;
    const float half_h = 0.5f * (p.z1 - p.z0);
    if (keep([&](const Eigen::Vector3f& ni) {
          return ni.dot(c) + p.r * std::hypot(ni.x(), ni.y()) + std::abs(ni.z()) * half_h;
        })) {
      out->pillars.push_back(static_cast<int>(i));
    }
  }
  for (std::size_t i = 0; i < targets_local_.size(); ++i) {
    const LocalTarget& g = targets_local_[i];
    const Eigen::Vector3f c = g.origin + 0.5f * (g.su * g.u + g.sv * g.v) - o;
    if (keep([&](const Eigen::Vector3f& ni) {
          return ni.dot(c) + 0.5f * (g.su * std::abs(ni.dot(g.u)) + g.sv * std::abs(ni.dot(g.v)));
        })) {
      out->targets.push_back(static_cast<int>(i));
    }
  }
}

bool Scene::Intersect(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Candidates& candidates,
                      Hit* hit) const {
  const Eigen::Vector3f inv(1.0f / d.x(), 1.0f / d.y(), 1.0f / d.z());
  float best = kInf;
  int best_axis = -1;  // face normal axis for boxes; 3 = pillar; 4 = target
  const SurfaceStyle* best_style = nullptr;
  Eigen::Vector3f best_normal = Eigen::Vector3f::Zero();
  float tu = 0, tv = 0;  // target coordinates

  // Room, seen from inside: the nearest exit across the three slabs.
  {
    float t_exit = kInf;
    int axis = 0, side = 0;
    for (int a = 0; a < 3; ++a) {
      const float t = ((d[a] > 0 ? room_local_.max[a] : room_local_.min[a]) - o[a]) * inv[a];
      if (t < t_exit) {
        t_exit = t;
        axis = a;
        side = d[a] > 0 ? 1 : 0;
      }
    }
    if (t_exit > 0 && t_exit < best) {
      best = t_exit;
      best_axis = axis;
      best_style = &room_faces_[axis == 2 ? 4 + side : 2 * axis + side];
      best_normal = Eigen::Vector3f::Zero();
      best_normal[axis] = side ? -1.0f : 1.0f;
    }
  }
  // Boxes, from outside: slab entry.
  for (const int bi : candidates.boxes) {
    const LocalBox& b = boxes_local_[static_cast<std::size_t>(bi)];
    float t_near = -kInf, t_far = kInf;
    int axis = 0;
    for (int a = 0; a < 3; ++a) {
      float t0 = (b.min[a] - o[a]) * inv[a], t1 = (b.max[a] - o[a]) * inv[a];
      if (t0 > t1) std::swap(t0, t1);
      if (t0 > t_near) {
        t_near = t0;
        axis = a;
      }
      t_far = std::min(t_far, t1);
    }
    if (t_near <= t_far && t_near > 1e-4f && t_near < best) {
      best = t_near;
      best_axis = axis;
      best_style = &b.style;
      best_normal = Eigen::Vector3f::Zero();
      best_normal[axis] = d[axis] > 0 ? -1.0f : 1.0f;
    }
  }
  // Pillars: |(o + t d).xy - c| = r, entering root.
  for (const int pi : candidates.pillars) {
    const LocalPillar& c = pillars_local_[static_cast<std::size_t>(pi)];
    const float ox = o.x() - c.cx, oy = o.y() - c.cy;
    const float a = d.x() * d.x() + d.y() * d.y();
    if (a < 1e-12f) continue;
    const float bh = ox * d.x() + oy * d.y();
    const float cc = ox * ox + oy * oy - c.r * c.r;
    const float disc = bh * bh - a * cc;
    if (disc < 0) continue;
    const float t = (-bh - std::sqrt(disc)) / a;
    if (t <= 1e-4f || t >= best) continue;
    const float z = o.z() + t * d.z();
    if (z < c.z0 || z > c.z1) continue;
    best = t;
    best_axis = 3;
    best_style = &c.style;
    const float px = ox + t * d.x(), py = oy + t * d.y();
    best_normal = Eigen::Vector3f(px / c.r, py / c.r, 0.0f);
    tu = std::atan2(py, px) * c.r;  // arc length in metres
    tv = z;
  }
  // Targets: plane hit inside the rectangle.
  for (const int ti : candidates.targets) {
    const LocalTarget& g = targets_local_[static_cast<std::size_t>(ti)];
    const float denom = g.n.dot(d);
    if (std::abs(denom) < 1e-6f) continue;
    const float t = g.n.dot(g.origin - o) / denom;
    if (t <= 1e-4f || t >= best) continue;
    const Eigen::Vector3f q = o + t * d - g.origin;
    const float s = q.dot(g.u), r = q.dot(g.v);
    if (s < 0 || r < 0 || s > g.su || r > g.sv) continue;
    best = t;
    best_axis = 4;
    best_style = &g.style;
    best_normal = denom < 0 ? g.n : Eigen::Vector3f(-g.n);
    tu = s;
    tv = r;
  }
  if (best_style == nullptr) return false;
  hit->t = best;
  hit->texture = best_style->texture;
  hit->gain = best_style->gain;
  hit->texels_per_m = best_style->texels_per_m;
  hit->cos_incidence = std::abs(best_normal.dot(d));
  if (best_axis <= 2) {
    FaceUv(best_axis, o + best * d, *best_style, &hit->u, &hit->v);
  } else {
    hit->u = tu * best_style->texels_per_m + best_style->offset_u;
    hit->v = tv * best_style->texels_per_m + best_style->offset_v;
  }
  return true;
}

std::string Scene::Describe() const {
  std::ostringstream os;
  os.precision(3);
  const Eigen::Vector3d e = room_.max - room_.min;
  os << "room " << e.x() << " x " << e.y() << " x " << e.z() << " m, " << boxes_.size() << " boxes, "
     << pillars_.size() << " pillars, " << targets_.size() << " targets, " << textures_.size() << " textures";
  return os.str();
}

}  // namespace attslam::synth
