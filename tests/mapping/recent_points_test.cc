// RecentPoints::Cull, ORB-SLAM's MapPointCulling, rule by rule at both sides of each boundary: the found ratio
// (0.25 kept, below erased), the two-keyframes-later observation count (2 erased, 3 kept), the end of probation
// (three keyframes later: leaves the list, stays in the map), and points already bad.
#include "runtime/mapping/recent_points.h"

#include <gtest/gtest.h>

#include <vector>

#include "tests/map/map_test_util.h"

namespace attslam::mapping {
namespace {

using map::KeyFrame;
using map::MapPoint;
using map::test_util::MapBuilder;

class RecentPointsTest : public ::testing::Test {
 protected:
  // Keyframes 10 .. 14; a point created by keyframe `first` and observed by `views` keyframes from it on.
  RecentPointsTest() {
    for (int id = 10; id <= 14; ++id) kfs_.push_back(m_.AddKeyFrame(id));
  }
  MapPoint* Point(map::KeyFrameId first, int views, int found = 1, int visible = 1) {
    std::vector<KeyFrame*> observers;
    for (int v = 0; v < views; ++v) observers.push_back(kfs_[first - 10 + v]);
    MapPoint* p = m_.AddPoint(observers);
    p->found = found;
    p->visible = visible;
    recent_.Add(p);
    return p;
  }
  std::vector<MapPoint*> Listed() const { return {recent_.points().begin(), recent_.points().end()}; }

  MapBuilder m_{10};
  std::vector<KeyFrame*> kfs_;
  RecentPoints recent_;
};

TEST_F(RecentPointsTest, FoundRatioBelowAQuarterIsErased) {
  MapPoint* quarter = Point(10, 2, /*found=*/1, /*visible=*/4);  // 0.25: kept
  MapPoint* below = Point(10, 2, 1, 5);                          // 0.2: erased
  MapPoint* zero = Point(10, 2, 0, 3);
  EXPECT_EQ(recent_.Cull(/*current=*/11, &m_.map), 2);
  EXPECT_FALSE(quarter->bad);
  EXPECT_TRUE(below->bad);
  EXPECT_TRUE(zero->bad);
  EXPECT_EQ(Listed(), (std::vector<MapPoint*>{quarter}));
  EXPECT_EQ(kfs_[0]->points[2], nullptr);  // erased points are unlinked from their keyframes
}

TEST_F(RecentPointsTest, TwoKeyFramesLaterTwoObservationsAreErasedThreeKept) {
  MapPoint* young = Point(11, 2);  // current - first = 1: too early to judge
  MapPoint* two = Point(10, 2);    // = 2, two views: erased
  MapPoint* three = Point(10, 3);  // = 2, three views: stays on probation
  EXPECT_EQ(recent_.Cull(12, &m_.map), 1);
  EXPECT_FALSE(young->bad);
  EXPECT_TRUE(two->bad);
  EXPECT_FALSE(three->bad);
  EXPECT_EQ(Listed(), (std::vector<MapPoint*>{young, three}));
}

TEST_F(RecentPointsTest, ThreeKeyFramesLaterThePointLeavesProbation) {
  MapPoint* survivor = Point(10, 3);
  MapPoint* two_views = Point(10, 2);  // the observation rule comes first: erased, not released
  EXPECT_EQ(recent_.Cull(13, &m_.map), 1);
  EXPECT_FALSE(survivor->bad);
  EXPECT_TRUE(two_views->bad);
  EXPECT_TRUE(Listed().empty());
  // Released: a later cull does not look at it any more, whatever its counts become.
  survivor->found = 0;
  EXPECT_EQ(recent_.Cull(14, &m_.map), 0);
  EXPECT_FALSE(survivor->bad);
}

TEST_F(RecentPointsTest, BadPointsLeaveTheListWithoutCounting) {
  MapPoint* merged = Point(10, 2);
  MapPoint* kept = Point(11, 3);
  m_.map.ErasePoint(merged);  // e.g. lost a fusion merge
  EXPECT_EQ(recent_.Cull(12, &m_.map), 0);
  EXPECT_EQ(Listed(), (std::vector<MapPoint*>{kept}));
  EXPECT_EQ(m_.map.NumGoodPoints(), 1);
}

TEST_F(RecentPointsTest, TheListKeepsItsOrderAndClearEmptiesIt) {
  MapPoint* a = Point(11, 2);
  MapPoint* b = Point(10, 2, 1, 10);
  MapPoint* c = Point(11, 3);
  EXPECT_EQ(recent_.Cull(11, &m_.map), 1);
  EXPECT_EQ(Listed(), (std::vector<MapPoint*>{a, c}));
  EXPECT_TRUE(b->bad);
  recent_.Clear();
  EXPECT_TRUE(Listed().empty());
}

}  // namespace
}  // namespace attslam::mapping
