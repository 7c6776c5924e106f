// Tracking's end of the link to mapping: a port that carries messages (pipeline/stage_port.h) and the
// pipeline's BA interrupt flag. Nothing else of mapping is reachable from tracking.
//
//   Send                 a MappingMessage down; pending replies are received first (the port's bound on its
//                        reply channel rests on that), then the message is counted as sent.
//   AcceptsKeyFrames     ORB-SLAM's AcceptKeyFrames: mapping is idle, i.e. every message sent has been replied
//                        to. Receives the pending replies without waiting. Reproduces the idle flag of a mapping
//                        thread that goes idle after a message when its queue is empty; always true with the
//                        synchronous link, whose replies come back inside Send.
//   AwaitSent            waits for the reply to the last message sent (the port's one blocking call); tracking
//                        uses it only for the snapshot of a freshly initialised map, which mapping publishes
//                        before it replies.
//   InterruptBundleAdjustment  raises the pipeline's flag (none in the synchronous mode: mapping is not running
//                        while tracking is).
//   TakeSnapshot         the port's: the newest snapshot, wait-free.
#pragma once

#include <cstdint>
#include <memory>

#include "runtime/map/local_map_snapshot.h"
#include "runtime/map/messages.h"
#include "runtime/pipeline/interrupt_flag.h"
#include "runtime/pipeline/stage_port.h"

namespace attslam::tracking {

using MappingPort = pipeline::StagePort<map::MappingMessage, map::MappingReply, map::LocalMapSnapshot>;

class MappingClient {
 public:
  // port: not null, outlives the client. ba_interrupt: the pipeline's flag, or null when there is none.
  MappingClient(MappingPort* port, pipeline::InterruptFlag* ba_interrupt);

  void Send(map::MappingMessage message);
  bool AcceptsKeyFrames();
  void AwaitSent();
  void InterruptBundleAdjustment() {
    if (ba_interrupt_ != nullptr) ba_interrupt_->Raise();
  }
  bool TakeSnapshot(std::shared_ptr<const map::LocalMapSnapshot>* current) { return port_->TakeSnapshot(current); }

  std::uint64_t sent() const { return sent_; }
  std::uint64_t processed() const { return processed_; }  // as of the last reply received

 private:
  void ReceivePending();

  MappingPort* port_;
  pipeline::InterruptFlag* ba_interrupt_;
  std::uint64_t sent_ = 0;
  std::uint64_t processed_ = 0;
};

}  // namespace attslam::tracking
