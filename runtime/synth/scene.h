// The synthetic world: a room that encloses the camera path, textured boxes and pillars kept clear of it, and
// optional flat targets (a checkerboard for geometry tests). Ray casting only: no triangles, no rasteriser.
//
// Coordinates are world metres (the trajectory's frame). Ray casting runs in float relative to the room centre,
// which keeps float precision at a few micrometres even in a 40 m hall.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

#include "kernels/common/status.h"
#include "runtime/synth/texture.h"

namespace attslam::synth {

// How a surface maps to a texture: texel = (surface coordinate in metres) * texels_per_m + offset.
struct SurfaceStyle {
  int texture = 0;
  float texels_per_m = 256.0f;
  float offset_u = 0.0f, offset_v = 0.0f;
  float gain = 1.0f;  // albedo scale, so faces of one object differ as they do under real light
};

struct Box {  // axis-aligned
  Eigen::Vector3d min, max;
  SurfaceStyle style;
};

struct Pillar {  // vertical cylinder
  Eigen::Vector2d center;
  double radius = 0.2;
  double z_min = 0, z_max = 0;
  SurfaceStyle style;
};

struct Target {  // a flat rectangle: origin + s * axis_u + t * axis_v, s in [0, size_u], t in [0, size_v]
  Eigen::Vector3d origin, axis_u, axis_v;  // axes orthonormal
  double size_u = 1, size_v = 1;
  SurfaceStyle style;  // texture coordinates start at the origin, u along axis_u, v along axis_v
};

// One ray hit: distance along the (unit) ray, texture coordinates in texels, and the cosine of incidence.
struct Hit {
  float t = 0;
  float u = 0, v = 0;
  float cos_incidence = 1;
  int texture = 0;
  float gain = 1;
  float texels_per_m = 1;  // converts a footprint in metres to texels (the level of detail)
};

struct SceneOptions {
  double wall_margin_m = 3.0;     // room walls this far beyond the camera path's bounding box (xy)
  double floor_margin_m = 1.4;    // floor below the lowest camera position
  double ceiling_margin_m = 1.0;  // ceiling above the highest
  double clearance_m = 0.6;       // obstacles stay this far from every camera position
  double obstacles_per_m2 = 0.3;  // boxes + pillars per square metre of floor
  int max_obstacles = 80;
  std::uint64_t seed = 1;

  Status Validate() const;
};

class Scene {
 public:
  Scene() = default;

  // A room around `camera_positions` with obstacles placed at random (seeded) but never within clearance of any
  // position. `textures` must not be empty; styles pick among them.
  static Result<Scene> BuildRoom(const std::vector<Eigen::Vector3d>& camera_positions, std::vector<MipTexture> textures,
                                 const SceneOptions& options);

  // An explicit scene (tests, or a user layout): room bounds, obstacles and targets as given. Every room face
  // uses room.style (with a per-face brightness).
  static Result<Scene> FromParts(const Box& room, std::vector<Box> boxes, std::vector<Pillar> pillars,
                                 std::vector<Target> targets, std::vector<MipTexture> textures);

  // The first camera position (by index) inside an obstacle, closer than `clearance` to one, or outside the room:
  // an error naming the index and the object. What BuildRoom guarantees, and what a user layout must satisfy.
  Status CheckClearance(const std::vector<Eigen::Vector3d>& camera_positions, double clearance) const;

  // The obstacles and targets a bundle of rays can hit: those not entirely outside the pyramid with apex `origin`
  // and edge directions corners[0..3] (in order around the pyramid). The renderer culls per 16 x 16 pixel tile,
  // so each pixel tests a handful of objects instead of all of them.
  struct Candidates {
    std::vector<int> boxes, pillars, targets;
  };
  void Cull(const Eigen::Vector3f& origin_local, const Eigen::Vector3f corners[4], Candidates* out) const;
  // Every object (no culling).
  void AllCandidates(Candidates* out) const;

  // Nearest surface along the ray o + t d (d unit), t > 0, among the room and `candidates`. Every ray from inside
  // the room hits something.
  bool Intersect(const Eigen::Vector3f& origin_local, const Eigen::Vector3f& dir, const Candidates& candidates,
                 Hit* hit) const;

  // World -> the float frame that Intersect works in.
  Eigen::Vector3f ToLocal(const Eigen::Vector3d& p_w) const { return (p_w - center_).cast<float>(); }

  const MipTexture& texture(int i) const { return textures_[static_cast<std::size_t>(i)]; }
  const Box& room() const { return room_; }
  const std::vector<Box>& boxes() const { return boxes_; }
  const std::vector<Pillar>& pillars() const { return pillars_; }
  std::string Describe() const;

 private:
  struct LocalBox {
    Eigen::Vector3f min, max;
    SurfaceStyle style;
  };
  struct LocalPillar {
    float cx, cy, r, z0, z1;
    SurfaceStyle style;
  };
  struct LocalTarget {
    Eigen::Vector3f origin, u, v, n;
    float su, sv;
    SurfaceStyle style;
  };
  void BuildLocal();

  Box room_;
  std::vector<Box> boxes_;
  std::vector<Pillar> pillars_;
  std::vector<Target> targets_;
  std::vector<MipTexture> textures_;
  // Per-face styles of the room (x-, x+, y-, y+, floor, ceiling).
  SurfaceStyle room_faces_[6];
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero();
  LocalBox room_local_{};
  std::vector<LocalBox> boxes_local_;
  std::vector<LocalPillar> pillars_local_;
  std::vector<LocalTarget> targets_local_;
};

}  // namespace attslam::synth
