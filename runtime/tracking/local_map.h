// The local map of tracking (ORB-SLAM's UpdateLocalMap and SearchLocalPoints), on the snapshot mapping published:
//
//   SelectKeyFrames  the local keyframes: every keyframe observing a point the frame already matched, ordered by
//                    votes (matched points it observes; ties: lower slot), then, for each in that order, up to 10
//                    of its best covisible keyframes not in the list yet, at most 80 in all. The best-voted one
//                    becomes the frame's reference keyframe.
//   ProjectPoints    the local points: every point of the local keyframes not matched yet, once, that lies in the
//                    frame's frustum (ORB-SLAM's isInFrustum): it projects into the image, its distance d to the
//                    camera centre is within [0.8 min_distance, 1.2 max_distance], and the viewing ray is within
//                    60 degrees of the point's mean viewing direction (cos >= 0.5). Each becomes a search window
//                    at its predicted level l (ScalePyramid::PredictLevel(d, max_distance)): radius
//                    r scale(l) with r = 2.5 when the ray is within 3.6 degrees of the normal (cos > 0.998), 4
//                    otherwise, times 5 in the two frames after a recovery; levels l-1 .. l.
//   Visibility       per snapshot point, since the last keyframe: `visible` counts frames whose frustum held it
//                    (matched points count when the keyframes are selected, the others when they pass the
//                    frustum test), `found` frames that kept it as an inlier after the local-map pose. Mapping's
//                    recent-point culling uses found / visible; TakeVisibility hands the counts to a keyframe.
//
// The snapshot is held here because everything else here is indexed by its slots: a new snapshot resizes and
// zeroes the counters and marks.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "runtime/frontend/frame_features.h"
#include "runtime/map/local_map_snapshot.h"
#include "runtime/map/messages.h"
#include "runtime/matching/matcher.h"
#include "runtime/tracking/frame_projector.h"
#include "runtime/tracking/tracked_frame.h"

namespace attslam::tracking {

class LocalMap {
 public:
  static constexpr std::size_t kMaxKeyFrames = 80;       // ORB-SLAM's UpdateLocalKeyFrames
  static constexpr int kNeighboursPerKeyFrame = 10;
  static constexpr double kViewingCosLimit = 0.5;       // at most 60 degrees from the mean view

  // Swaps in the newest snapshot if `take` has one (take(&snapshot) -> bool, e.g. the mailbox's TakeLatest:
  // the previous snapshot is handed back, never freed here). True if it did; counters and marks then start over.
  template <typename Take>
  bool Refresh(Take&& take) {
    if (!take(&snapshot_)) return false;
    Resize();
    return true;
  }
  // For tests and tools: adopts `snapshot` directly.
  void Reset(std::shared_ptr<const map::LocalMapSnapshot> snapshot) {
    snapshot_ = std::move(snapshot);
    Resize();
  }

  // Null before the first snapshot.
  const map::LocalMapSnapshot* snapshot() const { return snapshot_.get(); }

  // Chooses the local keyframes for `current`'s matches (and counts those points visible); returns the
  // best-voted keyframe's slot, or -1 when no matched point has an observer (no local map: tracking fails).
  int SelectKeyFrames(const TrackedFrame& current);
  // Builds refs() / ref_slots() from the local keyframes' points in current's frustum at current.T_c_w; returns
  // the number of local points considered (every point of the local keyframes not matched yet).
  int ProjectPoints(const TrackedFrame& current, const FrameProjector& projector,
                    const frontend::ScalePyramid& pyramid, bool after_recovery);
  // found += 1 for every point current matches now.
  void CountFound(const TrackedFrame& current);
  // Appends {id, visible, found} of every point with a non-zero count, in slot order, and zeroes the counts.
  void TakeVisibility(std::vector<map::PointVisibility>* out);

  std::span<const int> keyframes() const { return local_keyframes_; }
  std::span<const matching::ProjectedFeature> refs() const { return refs_; }
  std::span<const int> ref_slots() const { return ref_slot_; }
  int visible(int slot) const { return visible_[slot]; }
  int found(int slot) const { return found_[slot]; }

 private:
  void Resize();

  std::shared_ptr<const map::LocalMapSnapshot> snapshot_;
  std::vector<int> visible_, found_;        // per snapshot point, since the last keyframe
  std::vector<std::uint32_t> point_mark_;   // per snapshot point: == mark_ once taken in for this frame
  std::uint32_t mark_ = 0;                  // one per frame
  std::vector<int> keyframe_votes_;         // per snapshot keyframe; zero between frames
  std::vector<int> local_keyframes_;
  std::vector<matching::ProjectedFeature> refs_;
  std::vector<int> ref_slot_;               // snapshot point slot of refs_[r]
};

}  // namespace attslam::tracking
