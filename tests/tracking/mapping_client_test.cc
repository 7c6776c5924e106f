// MappingClient against a scripted port: what it sends, when it receives replies, what "mapping accepts
// keyframes" is for a given sequence of replies, and that the one blocking call is made only while a reply is
// outstanding. The links behind the port have their own tests (tests/pipeline/stage_links_test.cc).
#include "runtime/tracking/mapping_client.h"

#include <gtest/gtest.h>

#include <deque>
#include <memory>
#include <variant>
#include <vector>

namespace attslam::tracking {
namespace {

// Records every call; replies are queued by the test (Reply(n)) and handed out in order.
class ScriptedPort final : public MappingPort {
 public:
  void Send(map::MappingMessage message) override {
    events.push_back("send");
    sent.push_back(std::move(message));
  }
  bool TryReceive(map::MappingReply* reply) override {
    events.push_back("receive");
    if (replies.empty()) return false;
    *reply = replies.front();
    replies.pop_front();
    return true;
  }
  map::MappingReply AwaitReply(std::uint64_t count) override {
    events.push_back("await");
    awaited.push_back(count);
    return map::MappingReply{count};
  }
  bool TakeSnapshot(std::shared_ptr<const map::LocalMapSnapshot>* current) override {
    if (snapshot == nullptr) return false;
    *current = std::move(snapshot);
    return true;
  }

  void Reply(std::uint64_t processed) { replies.push_back(map::MappingReply{processed}); }

  std::vector<map::MappingMessage> sent;
  std::deque<map::MappingReply> replies;
  std::vector<std::uint64_t> awaited;
  std::vector<std::string> events;
  std::shared_ptr<const map::LocalMapSnapshot> snapshot;
};

TEST(MappingClient, AcceptsKeyFramesWhenEveryMessageSentHasBeenRepliedTo) {
  ScriptedPort port;
  MappingClient client(&port, nullptr);
  EXPECT_TRUE(client.AcceptsKeyFrames());  // nothing sent: idle
  client.Send(map::ResetMessage{1});
  client.Send(map::ResetMessage{2});
  EXPECT_EQ(client.sent(), 2u);
  EXPECT_FALSE(client.AcceptsKeyFrames());  // no reply yet: busy
  port.Reply(1);
  EXPECT_FALSE(client.AcceptsKeyFrames());  // the second is still in flight
  EXPECT_EQ(client.processed(), 1u);
  port.Reply(2);
  EXPECT_TRUE(client.AcceptsKeyFrames());
  EXPECT_EQ(client.processed(), 2u);
}

TEST(MappingClient, ReceivesEveryPendingReplyBeforeEachSend) {
  // The port's bound on its reply ring rests on this (stage_port.h): Send drains first, then sends.
  ScriptedPort port;
  MappingClient client(&port, nullptr);
  client.Send(map::ResetMessage{1});
  client.Send(map::ResetMessage{2});
  port.Reply(1);
  port.Reply(2);
  port.events.clear();
  client.Send(map::ResetMessage{3});
  EXPECT_EQ(port.events, (std::vector<std::string>{"receive", "receive", "receive", "send"}));
  EXPECT_TRUE(port.replies.empty());
  EXPECT_EQ(client.processed(), 2u);
  EXPECT_EQ(client.sent(), 3u);
  // Messages arrive in order and unchanged.
  ASSERT_EQ(port.sent.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(std::holds_alternative<map::ResetMessage>(port.sent[i]));
    EXPECT_EQ(std::get<map::ResetMessage>(port.sent[i]).new_map_id, i + 1);
  }
}

TEST(MappingClient, AwaitsOnlyWhileTheLastMessageIsUnanswered) {
  ScriptedPort port;
  MappingClient client(&port, nullptr);
  client.AwaitSent();  // nothing sent: no wait
  EXPECT_TRUE(port.awaited.empty());
  client.Send(map::InitialMapMessage{});
  client.AwaitSent();
  EXPECT_EQ(port.awaited, (std::vector<std::uint64_t>{1}));
  EXPECT_EQ(client.processed(), 1u);
  EXPECT_TRUE(client.AcceptsKeyFrames());
  client.AwaitSent();  // answered already
  EXPECT_EQ(port.awaited.size(), 1u);
  // A reply received on the way (here by Send's drain) makes the wait unnecessary too.
  client.Send(map::ResetMessage{1});
  port.Reply(2);
  EXPECT_TRUE(client.AcceptsKeyFrames());
  client.AwaitSent();
  EXPECT_EQ(port.awaited.size(), 1u);
}

TEST(MappingClient, InterruptRaisesThePipelinesFlagWhenThereIsOne) {
  ScriptedPort port;
  pipeline::InterruptFlag flag;
  MappingClient client(&port, &flag);
  EXPECT_FALSE(flag.raised());
  client.InterruptBundleAdjustment();
  EXPECT_TRUE(flag.raised());
  MappingClient without(&port, nullptr);
  without.InterruptBundleAdjustment();  // the synchronous pipeline: nothing to interrupt, no crash
}

TEST(MappingClient, TakeSnapshotIsThePorts) {
  ScriptedPort port;
  MappingClient client(&port, nullptr);
  std::shared_ptr<const map::LocalMapSnapshot> current;
  EXPECT_FALSE(client.TakeSnapshot(&current));
  auto s = std::make_shared<map::LocalMapSnapshot>();
  s->version = 9;
  port.snapshot = s;
  ASSERT_TRUE(client.TakeSnapshot(&current));
  EXPECT_EQ(current->version, 9u);
  EXPECT_FALSE(client.TakeSnapshot(&current));
}

}  // namespace
}  // namespace attslam::tracking
