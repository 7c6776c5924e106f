// SynchronousLink and ThreadedLink (stage_port.h): replies after every message with the running count, the
// snapshot of message n visible once reply n is received, more_pending, the reply ring's bound under the
// drain-before-send rule, Stop draining the queue, and a two-thread stress run (run it under the tsan preset).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

#include "runtime/pipeline/stage_port.h"
#include "runtime/pipeline/synchronous_link.h"
#include "runtime/pipeline/threaded_link.h"
#include "tests/support/stress_count.h"

namespace attslam::pipeline {
namespace {

struct Reply {
  std::uint64_t processed = 0;
};
static_assert(ProgressReply<Reply>);

using Port = StagePort<int, Reply, int>;

TEST(SynchronousLink, RunsTheStageInsideSendAndRepliesBeforeReturning) {
  std::vector<int> handled;
  std::vector<bool> more;
  SynchronousLink<int, Reply, int>* self = nullptr;
  SynchronousLink<int, Reply, int> link([&](int&& m, bool more_pending) {
    handled.push_back(m);
    more.push_back(more_pending);
    self->Publish(std::make_shared<const int>(10 * m));
  });
  self = &link;
  Port& port = link;
  std::shared_ptr<const int> snapshot;
  EXPECT_FALSE(port.TakeSnapshot(&snapshot));
  Reply reply;
  EXPECT_FALSE(port.TryReceive(&reply));
  for (int m = 1; m <= 3; ++m) {
    port.Send(int{m});
    ASSERT_EQ(handled.size(), static_cast<std::size_t>(m));  // handled inside Send
    ASSERT_TRUE(port.TryReceive(&reply));
    EXPECT_EQ(reply.processed, static_cast<std::uint64_t>(m));
    EXPECT_FALSE(port.TryReceive(&reply));
    ASSERT_TRUE(port.TakeSnapshot(&snapshot));
    EXPECT_EQ(*snapshot, 10 * m);
    EXPECT_FALSE(port.TakeSnapshot(&snapshot));  // nothing newer
  }
  EXPECT_EQ(more, (std::vector<bool>{false, false, false}));
  port.Send(4);
  EXPECT_EQ(port.AwaitReply(4).processed, 4u);
}

TEST(SynchronousLink, AwaitReplySkipsOlderReplies) {
  SynchronousLink<int, Reply, int> link([](int&&, bool) {});
  link.Send(1);
  link.Send(2);  // two pending replies: the most the ring holds
  EXPECT_EQ(link.AwaitReply(2).processed, 2u);
  Reply reply;
  EXPECT_FALSE(link.TryReceive(&reply));
}

// Breaks the drain-before-send rule: the third pending reply does not fit.
void SendThreeWithoutReceiving() {
  SynchronousLink<int, Reply, int> link([](int&&, bool) {});
  for (int i = 0; i < 3; ++i) link.Send(int{i});
}

TEST(SynchronousLinkDeathTest, SendingWithoutDrainingFillsTheRingAndAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(SendThreeWithoutReceiving(), "");
}

TEST(ThreadedLink, RepliesCountAndTheSnapshotOfMessageNIsThereOnceReplyNIsIn) {
  ThreadedLink<int, Reply, int>* self = nullptr;
  ThreadedLink<int, Reply, int> link(4, [&](int&& m, bool) { self->Publish(std::make_shared<const int>(10 * m)); });
  self = &link;
  ASSERT_TRUE(link.Start("test-stage", std::nullopt).ok());
  Port& port = link;
  std::shared_ptr<const int> snapshot;
  for (int m = 1; m <= 50; ++m) {
    Reply reply;
    while (port.TryReceive(&reply)) {
    }
    port.Send(int{m});
    const Reply r = port.AwaitReply(static_cast<std::uint64_t>(m));
    EXPECT_EQ(r.processed, static_cast<std::uint64_t>(m));
    ASSERT_TRUE(port.TakeSnapshot(&snapshot)) << m;
    EXPECT_EQ(*snapshot, 10 * m);  // published before the reply: never an older one
  }
  link.Stop();
}

TEST(ThreadedLink, MorePendingSaysAnotherMessageIsQueuedAndStopDrainsTheQueue) {
  std::vector<std::pair<int, bool>> seen;  // written by the stage thread, read after Stop (joined)
  ThreadedLink<int, Reply, int> link(4, [&](int&& m, bool more_pending) { seen.emplace_back(m, more_pending); });
  // Queued before the stage starts: it pops 1 with 2 and 3 behind it, then 2 with 3 behind it, then 3 alone.
  link.Send(1);
  link.Send(2);
  link.Send(3);
  ASSERT_TRUE(link.Start("test-stage", std::nullopt).ok());
  link.Stop();
  EXPECT_EQ(seen, (std::vector<std::pair<int, bool>>{{1, true}, {2, true}, {3, false}}));
  Reply reply, last;
  int replies = 0;
  while (link.TryReceive(&reply)) {
    ++replies;
    last = reply;
  }
  EXPECT_EQ(replies, 3);
  EXPECT_EQ(last.processed, 3u);
}

TEST(ThreadedLink, InterruptFlagIsSharedByBothSides) {
  std::atomic<bool> seen_raised{false};
  ThreadedLink<int, Reply, int>* self = nullptr;
  ThreadedLink<int, Reply, int> link(1, [&](int&&, bool) { seen_raised = self->interrupt().raised(); });
  self = &link;
  ASSERT_TRUE(link.Start("test-stage", std::nullopt).ok());
  link.interrupt().Raise();
  link.Send(1);
  link.AwaitReply(1);
  EXPECT_TRUE(seen_raised.load());
  link.Stop();
}

// The upstream keeps the drain-before-send rule and asks "idle?" (every message replied to) between sends, as
// tracking does; a slow stage keeps the message queue full. The reply ring (capacity 1 + 2 -> 4) must never
// fill (the link aborts if it does), replies must count up by one, and the last snapshot must be the last one.
TEST(ThreadedLink, StressWithAFullQueueNeverFillsTheReplyRing) {
  constexpr int kMessages = static_cast<int>(attslam::testing::StressCount(20000));
  ThreadedLink<int, Reply, int>* self = nullptr;
  std::uint64_t work = 0;
  ThreadedLink<int, Reply, int> link(1, [&](int&& m, bool) {
    for (int i = 0; i < (m % 7) * 50; ++i) work += static_cast<std::uint64_t>(i) ^ work;  // uneven stage times
    if (m % 16 == 0 || m == kMessages) self->Publish(std::make_shared<const int>(m));
  });
  self = &link;
  ASSERT_TRUE(link.Start("test-stage", std::nullopt).ok());
  std::uint64_t processed = 0, sent = 0;
  int idle_seen = 0;
  std::shared_ptr<const int> snapshot;
  for (int m = 1; m <= kMessages; ++m) {
    Reply reply;
    while (link.TryReceive(&reply)) {
      ASSERT_EQ(reply.processed, processed + 1);
      processed = reply.processed;
    }
    idle_seen += processed == sent;
    link.TakeSnapshot(&snapshot);
    link.Send(int{m});
    ++sent;
  }
  const Reply last = link.AwaitReply(sent);
  EXPECT_EQ(last.processed, static_cast<std::uint64_t>(kMessages));
  ASSERT_TRUE(link.TakeSnapshot(&snapshot));
  EXPECT_EQ(*snapshot, kMessages);
  EXPECT_GT(idle_seen, 0);
  link.Stop();
  snapshot.reset();
}

}  // namespace
}  // namespace attslam::pipeline
