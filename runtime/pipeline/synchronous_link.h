// SynchronousLink: a StagePort (stage_port.h) whose downstream stage runs inside Send, on the caller's thread.
// The deterministic mode: the same input gives the same output, bit for bit.
//
// Send hands the message to the stage's process function (more_pending is always false: nothing else can be
// queued), then queues the reply {processed = messages handled so far}, so the reply is there when Send returns
// and the downstream stage is idle whenever the upstream one looks. A snapshot the stage publishes from inside
// process goes to a plain slot that TakeSnapshot empties. Single-threaded throughout; the reply ring is the same
// SpscQueue as the threaded link's, so that a caller breaking the drain-before-send rule of stage_port.h fails
// here too, deterministically, instead of only under load with two threads.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <utility>

#include "kernels/common/status.h"
#include "runtime/pipeline/spsc_queue.h"
#include "runtime/pipeline/stage_port.h"

namespace attslam::pipeline {

template <typename Message, ProgressReply Reply, typename Snapshot>
class SynchronousLink final : public StagePort<Message, Reply, Snapshot> {
 public:
  // The downstream stage: handles one message (and may call Publish meanwhile).
  using ProcessFn = std::function<void(Message&&, bool more_pending)>;
  // With the drain-before-send rule at most one reply is pending; one spare slot.
  static constexpr std::size_t kReplyCapacity = 2;

  explicit SynchronousLink(ProcessFn process) : process_(std::move(process)), replies_(kReplyCapacity) {
    ATTSLAM_CHECK(process_ != nullptr);
  }

  void Send(Message message) override {
    process_(std::move(message), /*more_pending=*/false);
    Reply reply;
    reply.processed = ++processed_;
    ATTSLAM_CHECK(replies_.TryPush(std::move(reply)));  // full: the caller did not drain before sending
  }
  bool TryReceive(Reply* reply) override { return replies_.TryPop(reply); }
  Reply AwaitReply(std::uint64_t count) override {
    ATTSLAM_CHECK(count >= 1 && count <= processed_);
    Reply reply;
    do {
      ATTSLAM_CHECK(replies_.TryPop(&reply));  // empty: that reply was received already
    } while (reply.processed < count);
    return reply;
  }
  bool TakeSnapshot(std::shared_ptr<const Snapshot>* current) override {
    if (latest_ == nullptr) return false;
    *current = std::move(latest_);  // leaves latest_ empty
    return true;
  }

  // Downstream, from inside process: the newest snapshot replaces one not yet taken.
  void Publish(std::shared_ptr<const Snapshot> snapshot) { latest_ = std::move(snapshot); }

 private:
  ProcessFn process_;
  SpscQueue<Reply> replies_;
  std::uint64_t processed_ = 0;
  std::shared_ptr<const Snapshot> latest_;
};

}  // namespace attslam::pipeline
