#include "runtime/tracking/tracked_frame.h"

namespace attslam::tracking {

void TrackedFrame::ClearMatches() {
  point_slot.assign(features.size(), -1);
  outlier.assign(features.size(), 0);
}

void TrackedFrame::StoreIds(const map::LocalMapSnapshot& snapshot) {
  point_id.assign(point_slot.size(), map::kNoId);
  for (std::size_t i = 0; i < point_slot.size(); ++i) {
    if (point_slot[i] >= 0 && !outlier[i]) point_id[i] = snapshot.points[point_slot[i]].id;
  }
}

void TrackedFrame::CarryMatches(const map::LocalMapSnapshot& snapshot) {
  for (std::size_t i = 0; i < point_slot.size(); ++i) {
    if (point_slot[i] < 0) continue;
    point_slot[i] = snapshot.PointSlot(point_id[i]);
  }
}

int TrackedFrame::NumMatches() const {
  int n = 0;
  for (std::size_t i = 0; i < point_slot.size(); ++i) n += point_slot[i] >= 0 && !outlier[i];
  return n;
}

std::shared_ptr<map::KeyFrameData> MakeKeyFrameData(const TrackedFrame& frame, map::KeyFrameId id) {
  auto data = std::make_shared<map::KeyFrameData>();
  data->id = id;
  data->frame_index = frame.index;
  data->stamp = frame.stamp;
  data->features = frame.features;
  data->weights = frame.weights;
  return data;
}

}  // namespace attslam::tracking
