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
#pragma once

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

  // capacity: messages in flight (>= 1, rounded up to a power of two as SpscQueue does).
  ThreadedLink(std::size_t capacity, ProcessFn process)
      : messages_(capacity), replies_(messages_.capacity() + 2), process_(std::move(process)) {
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
    ATTSLAM_CHECK(count >= 1 && count <= sent_ && thread_.has_value());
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

 private:
  void Run() {
    Message message;
    std::uint64_t processed = 0;
    while (messages_.Pop(&message)) {
      process_(std::move(message), messages_.size_approx() > 0);
      Reply reply;
      reply.processed = ++processed;
      ATTSLAM_CHECK(replies_.TryPush(std::move(reply)));  // cannot fill while the upstream keeps the rule
    }
  }

  SpscQueue<Message> messages_;
  SpscQueue<Reply> replies_;
  SnapshotMailbox<Snapshot> mailbox_;
  InterruptFlag interrupt_;
  ProcessFn process_;
  std::uint64_t sent_ = 0;  // upstream thread only
  std::optional<StageThread> thread_;
};

}  // namespace attslam::pipeline
