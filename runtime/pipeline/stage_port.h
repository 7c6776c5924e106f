// StagePort<Message, Reply, Snapshot>: all that an upstream stage (tracking) holds of the link to the downstream
// stage it feeds (mapping). Messages go down, typed replies and snapshots come back; there is no pointer to the
// other stage and no shared state besides what the link carries.
//
//   Send          hands one message down. Never waits for the downstream stage to handle it (a threaded link
//                 only waits while its bounded queue is full; the synchronous link runs the stage inside).
//   TryReceive    the oldest reply not yet received, without waiting.
//   AwaitReply    waits until the reply to message number `count` (counting from 1) has arrived. The one blocking
//                 call of a pipeline: the caller makes it only when it cannot go on without the downstream
//                 stage's answer (tracking, for the snapshot of a freshly initialised map).
//   TakeSnapshot  the newest published snapshot, if newer than *current (SnapshotMailbox::TakeLatest).
//
// Replies are cumulative progress reports (ProgressReply): the downstream runner sends one after every message it
// has handled, carrying how many it has handled in all. So "the downstream stage is idle" is, for the sender,
// "every message I sent has been replied to", and a later reply makes every earlier one redundant.
//
// The reply channel is bounded, and its bound rests on one rule for the caller: receive every pending reply
// (TryReceive until false) before each Send. Then the replies pending at any time belong to messages that were
// not yet handled at the last drain, at most (the message queue's capacity + 1 in flight) + 1 just sent, and a
// reply channel of capacity >= message capacity + 2 can never fill (the links check it).
//
// Implementations: SynchronousLink (synchronous_link.h, the downstream stage runs inside Send) and ThreadedLink
// (threaded_link.h, its own thread behind two SPSC queues and a snapshot mailbox).
#pragma once

#include <concepts>
#include <cstdint>
#include <memory>
#include <type_traits>

namespace attslam::pipeline {

// A reply that says how many messages the downstream stage has handled since the link started.
template <typename R>
concept ProgressReply = std::default_initializable<R> && std::is_nothrow_move_constructible_v<R> &&
                        std::is_nothrow_move_assignable_v<R> && requires(R r, std::uint64_t n) {
                          r.processed = n;
                          { r.processed } -> std::convertible_to<std::uint64_t>;
                        };

template <typename Message, ProgressReply Reply, typename Snapshot>
class StagePort {
 public:
  virtual ~StagePort() = default;
  virtual void Send(Message message) = 0;
  virtual bool TryReceive(Reply* reply) = 0;
  // Receives replies until one with processed >= count (count >= 1, at most the number of messages sent; a
  // programmer error otherwise) and returns it.
  virtual Reply AwaitReply(std::uint64_t count) = 0;
  virtual bool TakeSnapshot(std::shared_ptr<const Snapshot>* current) = 0;
};

}  // namespace attslam::pipeline
