// ThreadedLink: a StagePort (stage_port.h) whose downstream stage runs on its own StageThread.
//
//   upstream -> downstream  messages, SpscQueue<Message> of the given capacity (Send waits while it is full)
//   downstream -> upstream  replies, SpscQueue<Reply> of capacity messages + 2, which cannot fill (stage_port.h)
//                           snapshots, SnapshotMailbox<Snapshot>
//   either way              an InterruptFlag that the link owns and hands to both stages (interrupt())
//
// The runner (the stage thread's body) pops a message, calls process(message, more_pending = another message is
// already queued), then pushes the reply {processed = messages handled so far}. It publishes nothing itself:
// the stage publishes through Publish from inside process.
//
// Ordering, all through the queues' release/acquire pairs (spsc_queue.h) and the mailbox's exchanges: a snapshot
// published while handling message n is in the mailbox before reply n is pushed (the mailbox exchange is
// sequenced before the reply's release store), so an upstream stage that has received reply n finds that
// snapshot (or a newer one) with its next TakeSnapshot. That is what AwaitReply relies on.
//
// Threads: Send, TryReceive, AwaitReply, TakeSnapshot, Start and Stop on the upstream thread; Publish on the
// stage thread (from inside process); interrupt() from either. Stop before destroying whatever process touches.
//
// Relayed: a stage in between (slam/saliency_stage.h) may be the one that calls Send, on its own thread, while
// the first stage still receives the replies and snapshots. The first stage then counts its own messages and
// waits with AwaitProcessed (AwaitReply's check reads the Send-side count), and the reply channel must hold the
// messages the relay can keep in flight too: pass reply_capacity >= every message that can be unreplied between
// two drains by the first stage.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <utility>

#include "kernels/common/status.h"
#include "runtime/pipeline/interrupt_flag.h"
#include "runtime/pipeline/snapshot_mailbox.h"
#include "runtime/pipeline/spsc_queue.h"
#include "runtime/pipeline/stage_port.h"
#include "runtime/pipeline/stage_thread.h"

namespace attslam::pipeline {

template <typename Message, ProgressReply Reply, typename Snapshot>
class ThreadedLink final : public StagePort<Message, Reply, Snapshot> {
 public:
  using ProcessFn = std::function<void(Message&&, bool more_pending)>;

  // capacity: messages in flight (>= 1, rounded up to a power of two as SpscQueue does). reply_capacity: 0 for
  // the direct use (capacity + 2, see stage_port.h), more behind a relay (above).
  ThreadedLink(std::size_t capacity, ProcessFn process, std::size_t reply_capacity = 0)
      : messages_(capacity),
        replies_(std::max(messages_.capacity() + 2, reply_capacity)),
        process_(std::move(process)) {
    ATTSLAM_CHECK(process_ != nullptr);
  }
  ~ThreadedLink() override { Stop(); }
  ThreadedLink(const ThreadedLink&) = delete;
  ThreadedLink& operator=(const ThreadedLink&) = delete;

  // Starts the stage thread (named `name`, pinned to `core` if given; StageThread::Start's errors). Once.
  Status Start(std::string name, std::optional<int> core) {
    ATTSLAM_CHECK(!thread_.has_value());
    Result<StageThread> thread = StageThread::Start(std::move(name), core, [this](std::stop_token) { Run(); });
    if (!thread.ok()) return thread.status();
    thread_.emplace(std::move(*thread));
    return Status::Ok();
  }

  // End of stream: closes the message queue, lets the stage handle what is queued, and joins it. Idempotent.
  void Stop() {
    if (!thread_) return;
    messages_.Close();
    thread_->Join();
    thread_.reset();
  }

  void Send(Message message) override {
    ++sent_;
    messages_.Push(std::move(message));
  }
  bool TryReceive(Reply* reply) override { return replies_.TryPop(reply); }
  Reply AwaitReply(std::uint64_t count) override {
    ATTSLAM_CHECK(count >= 1 && count <= sent_);
    return AwaitProcessed(count);
  }
  // AwaitReply without its check against this link's own Send count (the relayed use, above): the caller
  // guarantees that message `count` was or will be sent.
  Reply AwaitProcessed(std::uint64_t count) {
    ATTSLAM_CHECK(count >= 1 && thread_.has_value());
    Reply reply;
    do {
      ATTSLAM_CHECK(replies_.Pop(&reply));  // the reply queue is never closed: Pop returns true or waits
    } while (reply.processed < count);
    return reply;
  }
  bool TakeSnapshot(std::shared_ptr<const Snapshot>* current) override { return mailbox_.TakeLatest(current); }

  // Downstream, from inside process.
  void Publish(std::shared_ptr<const Snapshot> snapshot) { mailbox_.Publish(std::move(snapshot)); }

  InterruptFlag& interrupt() { return interrupt_; }
  // Messages the stage has handled so far, from any thread (acquire). A relay compares it with what it forwarded
  // to tell whether the stage is busy.
  std::uint64_t processed() const { return processed_.load(std::memory_order_acquire); }
  // CPU seconds the stage thread used, once stopped (0 before).
  double stage_cpu_s() const { return stage_cpu_s_; }

 private:
  void Run() {
    Message message;
    std::uint64_t processed = 0;
    while (messages_.Pop(&message)) {
      process_(std::move(message), messages_.size_approx() > 0);
      Reply reply;
      reply.processed = ++processed;
      processed_.store(processed, std::memory_order_release);
      ATTSLAM_CHECK(replies_.TryPush(std::move(reply)));  // cannot fill while the upstream keeps the rule
    }
    stage_cpu_s_ = CurrentThreadCpuSeconds();  // read after Stop's join
  }

  SpscQueue<Message> messages_;
  SpscQueue<Reply> replies_;
  SnapshotMailbox<Snapshot> mailbox_;
  InterruptFlag interrupt_;
  ProcessFn process_;
  std::uint64_t sent_ = 0;  // upstream thread only
  double stage_cpu_s_ = 0;  // stage thread, then (after the join) anyone
  std::atomic<std::uint64_t> processed_{0};
  std::optional<StageThread> thread_;
};

}  // namespace attslam::pipeline
