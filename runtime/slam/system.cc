#include "runtime/slam/system.h"

#include <atomic>
#include <optional>
#include <string>
#include <thread>

#include "runtime/pipeline/snapshot_mailbox.h"
#include "runtime/pipeline/spsc_queue.h"
#include "runtime/pipeline/stage_thread.h"

namespace attslam::slam {

Status SystemOptions::Validate() const {
  ATTSLAM_RETURN_IF_ERROR(tracking.Validate());
  ATTSLAM_RETURN_IF_ERROR(mapping.Validate());
  if (threads != 1 && threads != 2) {
    return Status::InvalidArgument("threads: expected 1 (synchronous) or 2 (tracking + mapping), got " +
                                   std::to_string(threads));
  }
  if (queue_capacity < 1) return Status::InvalidArgument("queue_capacity: expected >= 1");
  return Status::Ok();
}

// Synchronous: mapping runs inside Send, on the caller's thread; the snapshot is handed over directly.
class System::SyncLink final : public tracking::MappingLink {
 public:
  SyncLink(const mapping::LocalMapperOptions& options, const Camera& camera, const frontend::ScalePyramid& pyramid,
           kernels::Isa isa)
      : mapper_(options, camera, pyramid, isa,
                [this](std::shared_ptr<const map::LocalMapSnapshot> s) { latest_ = std::move(s); }, nullptr) {}

  void Send(map::MappingMessage message) override { mapper_.Process(std::move(message), false); }
  bool TakeSnapshot(std::shared_ptr<const map::LocalMapSnapshot>* current) override {
    if (latest_ == nullptr) return false;
    *current = std::move(latest_);  // leaves latest_ empty
    return true;
  }
  bool AcceptsKeyFrames() const override { return true; }
  void InterruptBundleAdjustment() override {}
  void WaitUntilProcessed() override {}

  mapping::LocalMapper& mapper() { return mapper_; }

 private:
  mapping::LocalMapper mapper_;
  std::shared_ptr<const map::LocalMapSnapshot> latest_;
};

// Threaded: keyframe messages through an SPSC queue to the mapping thread; snapshots back through the mailbox.
class System::ThreadedLink final : public tracking::MappingLink {
 public:
  ThreadedLink(const mapping::LocalMapperOptions& options, const Camera& camera,
               const frontend::ScalePyramid& pyramid, kernels::Isa isa, int queue_capacity)
      : queue_(static_cast<std::size_t>(queue_capacity)),
        mapper_(options, camera, pyramid, isa,
                [this](std::shared_ptr<const map::LocalMapSnapshot> s) { mailbox_.Publish(std::move(s)); },
                &ba_interrupt_) {}

  Status Start(std::optional<int> core) {
    Result<pipeline::StageThread> thread =
        pipeline::StageThread::Start("attslam-mapping", core, [this](std::stop_token) { Run(); });
    if (!thread.ok()) return thread.status();
    thread_.emplace(std::move(*thread));
    return Status::Ok();
  }

  void Stop() {
    if (!thread_) return;
    queue_.Close();
    thread_->Join();
    thread_.reset();
  }

  void Send(map::MappingMessage message) override {
    ++sent_;
    queue_.Push(std::move(message));
  }
  bool TakeSnapshot(std::shared_ptr<const map::LocalMapSnapshot>* current) override {
    return mailbox_.TakeLatest(current);
  }
  bool AcceptsKeyFrames() const override { return idle_.load(std::memory_order_acquire); }
  void InterruptBundleAdjustment() override { ba_interrupt_.Raise(); }
  void WaitUntilProcessed() override {
    // The one wait on the tracking path: after initialisation, for the map mapping builds from it. Mapping
    // publishes before it counts a message as processed, so the snapshot is in the mailbox when this returns.
    for (;;) {
      const std::uint64_t done = processed_.load(std::memory_order_acquire);
      if (done >= sent_) return;
      processed_.wait(done, std::memory_order_acquire);
    }
  }

  mapping::LocalMapper& mapper() { return mapper_; }

 private:
  void Run() {
    map::MappingMessage message;
    while (queue_.Pop(&message)) {
      idle_.store(false, std::memory_order_release);
      mapper_.Process(std::move(message), queue_.size_approx() > 0);
      if (queue_.size_approx() == 0) idle_.store(true, std::memory_order_release);
      processed_.fetch_add(1, std::memory_order_release);
      processed_.notify_all();
    }
    idle_.store(true, std::memory_order_release);
  }

  pipeline::SpscQueue<map::MappingMessage> queue_;
  pipeline::SnapshotMailbox<map::LocalMapSnapshot> mailbox_;
  pipeline::InterruptFlag ba_interrupt_;  // before mapper_, which holds a pointer to it
  mapping::LocalMapper mapper_;
  std::atomic<bool> idle_{true};
  std::uint64_t sent_ = 0;  // tracking thread only
  std::atomic<std::uint64_t> processed_{0};
  std::optional<pipeline::StageThread> thread_;
};

Result<std::unique_ptr<System>> System::Create(const SystemOptions& options, const Camera& camera) {
  ATTSLAM_RETURN_IF_ERROR(options.Validate());
  ATTSLAM_ASSIGN_OR_RETURN(const kernels::Isa isa, kernels::IsaFromEnvironment());
  const frontend::ScalePyramid pyramid =
      frontend::ScalePyramid::Make(options.tracking.orb.levels, options.tracking.orb.scale_factor);
  std::unique_ptr<System> system(new System());
  if (options.threads == 1) {
    auto link = std::make_unique<SyncLink>(options.mapping, camera, pyramid, isa);
    system->mapper_ = &link->mapper();
    system->link_ = std::move(link);
  } else {
    auto link = std::make_unique<ThreadedLink>(options.mapping, camera, pyramid, isa, options.queue_capacity);
    ATTSLAM_RETURN_IF_ERROR(link->Start(options.pin_cores ? std::optional<int>(1) : std::nullopt));
    system->mapper_ = &link->mapper();
    system->link_ = std::move(link);
  }
  ATTSLAM_ASSIGN_OR_RETURN(system->tracker_, tracking::Tracker::Create(options.tracking, camera, system->link_.get()));
  return system;
}

System::~System() { Finish(); }

Result<tracking::FrameResult> System::ProcessFrame(const cv::Mat& image, std::int64_t index, TimestampNs stamp) {
  ATTSLAM_CHECK(!finished_);
  return tracker_->Track(image, index, stamp);
}

void System::Finish() {
  if (finished_) return;
  finished_ = true;
  if (auto* threaded = dynamic_cast<ThreadedLink*>(link_.get())) threaded->Stop();
}

std::vector<mapping::KeyFrameRecord> System::KeyFrames() const { return mapper_->KeyFrames(); }
const mapping::MappingStats& System::mapping_stats() const { return mapper_->stats(); }
int System::map_points() const { return mapper_->map_points(); }
int System::resets() const { return tracker_->resets(); }

}  // namespace attslam::slam
