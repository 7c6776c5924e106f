#include "runtime/tracking/mapping_client.h"

#include <utility>

#include "kernels/common/status.h"

namespace attslam::tracking {

MappingClient::MappingClient(MappingPort* port, pipeline::InterruptFlag* ba_interrupt)
    : port_(port), ba_interrupt_(ba_interrupt) {
  ATTSLAM_CHECK(port_ != nullptr);
}

void MappingClient::ReceivePending() {
  map::MappingReply reply;
  while (port_->TryReceive(&reply)) processed_ = reply.processed;
}

void MappingClient::Send(map::MappingMessage message) {
  ReceivePending();
  ++sent_;
  port_->Send(std::move(message));
}

bool MappingClient::AcceptsKeyFrames() {
  ReceivePending();
  return processed_ == sent_;
}

void MappingClient::AwaitSent() {
  if (processed_ < sent_) processed_ = port_->AwaitReply(sent_).processed;
}

}  // namespace attslam::tracking
