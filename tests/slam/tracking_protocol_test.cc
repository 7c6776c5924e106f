// Tracker and mapping joined by messages only, on a rendered sequence: a port between them that counts what
// crosses it. The first message is the InitialMapMessage and the one blocking call (AwaitReply) follows it and
// nothing else; every keyframe the tracker reports is one NewKeyFrameMessage with consecutive ids and its frame's
// map; resets are ResetMessages. Both links behind the port (synchronous and threaded) must give that protocol.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <variant>
#include <vector>

#include "kernels/common/isa.h"
#include "runtime/core/camera.h"
#include "runtime/io/sequence.h"
#include "runtime/mapping/local_mapper.h"
#include "runtime/pipeline/synchronous_link.h"
#include "runtime/pipeline/threaded_link.h"
#include "runtime/synth/synthesize.h"
#include "runtime/tracking/tracker.h"

namespace attslam::tracking {
namespace {

namespace fs = std::filesystem;
using Snapshot = map::LocalMapSnapshot;

template <typename... F>
struct Overloaded : F... {
  using F::operator()...;
};
// C++20 deduces this from an aggregate initialiser by itself, but clang 14 does not implement that (P1816).
template <typename... F>
Overloaded(F...) -> Overloaded<F...>;

// Forwards to `inner` and records every message (by type, with std::visit: a new message type is a compile error
// here until the test says what to record for it) and every blocking call.
class CountingPort final : public MappingPort {
 public:
  explicit CountingPort(MappingPort* inner) : inner_(inner) {}

  void Send(map::MappingMessage message) override {
    std::visit(Overloaded{[&](const map::InitialMapMessage& m) { log.push_back({'I', m.map_id, m.kf2->id}); },
                          [&](const map::NewKeyFrameMessage& m) { log.push_back({'K', m.map_id, m.data->id}); },
                          [&](const map::ResetMessage& m) { log.push_back({'R', m.new_map_id, map::kNoId}); },
                          [&](const map::EndOfStreamMessage&) { log.push_back({'E', -1, map::kNoId}); }},
               message);
    inner_->Send(std::move(message));
  }
  bool TryReceive(map::MappingReply* reply) override { return inner_->TryReceive(reply); }
  map::MappingReply AwaitReply(std::uint64_t count) override {
    log.push_back({'W', -1, static_cast<map::KeyFrameId>(count)});
    return inner_->AwaitReply(count);
  }
  bool TakeSnapshot(std::shared_ptr<const Snapshot>* current) override { return inner_->TakeSnapshot(current); }

  struct Entry {
    char kind;  // I(nitial map), K(eyframe), R(eset), E(nd of stream), W(ait)
    int map_id;
    map::KeyFrameId id;  // keyframe id (I: of keyframe 2); W: the count awaited
  };
  std::vector<Entry> log;

 private:
  MappingPort* inner_;
};

class TrackingProtocol : public ::testing::TestWithParam<int> {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("attslam_protocol_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    synth::SynthOptions so;
    so.out = *dir_ / "sequence";
    so.duration_s = 8.0;
    ASSERT_TRUE(synth::Synthesize(so).ok());
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* TrackingProtocol::dir_ = nullptr;

TEST_P(TrackingProtocol, MessagesOnlyAndOneWaitPerInitialisation) {
  const int threads = GetParam();
  Result<io::Sequence> seq = io::OpenSequence(*dir_ / "sequence");
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  Result<Camera> camera = Camera::Create(seq->camera);
  ASSERT_TRUE(camera.ok());
  const TrackerOptions options;
  const frontend::ScalePyramid pyramid = frontend::ScalePyramid::Make(options.orb.levels, options.orb.scale_factor);
  const kernels::Isa isa = kernels::IsaFromEnvironment().value();

  // The pipeline of slam/system.cc, built by hand around the counting port.
  std::optional<mapping::LocalMapper> mapper;
  std::unique_ptr<pipeline::SynchronousLink<map::MappingMessage, map::MappingReply, Snapshot>> sync;
  std::unique_ptr<pipeline::ThreadedLink<map::MappingMessage, map::MappingReply, Snapshot>> threaded;
  auto process = [&](map::MappingMessage&& m, bool more) { mapper->Process(std::move(m), more); };
  MappingPort* inner = nullptr;
  pipeline::InterruptFlag* flag = nullptr;
  if (threads == 1) {
    sync = std::make_unique<pipeline::SynchronousLink<map::MappingMessage, map::MappingReply, Snapshot>>(process);
    mapper.emplace(mapping::LocalMapperOptions{}, *camera, pyramid, isa,
                   [&](std::shared_ptr<const Snapshot> s) { sync->Publish(std::move(s)); }, nullptr);
    inner = sync.get();
  } else {
    threaded = std::make_unique<pipeline::ThreadedLink<map::MappingMessage, map::MappingReply, Snapshot>>(8, process);
    flag = &threaded->interrupt();
    mapper.emplace(mapping::LocalMapperOptions{}, *camera, pyramid, isa,
                   [&](std::shared_ptr<const Snapshot> s) { threaded->Publish(std::move(s)); }, flag);
    ASSERT_TRUE(threaded->Start("test-mapping", std::nullopt).ok());
    inner = threaded.get();
  }
  CountingPort port(inner);
  Result<std::unique_ptr<Tracker>> tracker = Tracker::Create(options, *camera, &port, flag);
  ASSERT_TRUE(tracker.ok()) << tracker.status().ToString();

  std::vector<FrameResult> results;
  for (std::size_t i = 0; i < seq->frames.size(); ++i) {
    Result<FrameResult> r = (*tracker)->Track(seq->LoadImage(i).value(), static_cast<std::int64_t>(i),
                                              seq->frames[i].t_ns);
    ASSERT_TRUE(r.ok());
    results.push_back(*r);
  }
  if (threaded) threaded->Stop();

  // What the tracker reported, against what crossed the port, in order.
  std::vector<CountingPort::Entry> expected;
  int initialisations = 0;
  for (const FrameResult& r : results) {
    if (r.reset_here) expected.push_back({'R', r.map_id, map::kNoId});
    if (r.initialized_here) ++initialisations;
    if (r.keyframe && !r.initialized_here) expected.push_back({'K', r.map_id, r.reference_kf});
  }
  ASSERT_GE(initialisations, 1);
  std::vector<CountingPort::Entry> without_init;
  std::uint64_t sent = 0;
  int waits = 0;
  for (std::size_t e = 0; e < port.log.size(); ++e) {
    const CountingPort::Entry& entry = port.log[e];
    if (entry.kind == 'W') {
      // The one wait: right after an initial map, for the reply to it (the last message sent).
      ++waits;
      ASSERT_GT(e, 0u);
      EXPECT_EQ(port.log[e - 1].kind, 'I');
      EXPECT_EQ(static_cast<std::uint64_t>(entry.id), sent);
      continue;
    }
    ++sent;
    if (entry.kind != 'I') without_init.push_back(entry);
  }
  ASSERT_FALSE(port.log.empty());
  EXPECT_EQ(port.log.front().kind, 'I');
  int initial_maps = 0;
  for (const auto& entry : port.log) initial_maps += entry.kind == 'I';
  EXPECT_EQ(waits, initial_maps);
  EXPECT_GE(initial_maps, initialisations);  // an initial map that mapping rejects is not an initialisation
  ASSERT_EQ(without_init.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(without_init[i].kind, expected[i].kind) << i;
    EXPECT_EQ(without_init[i].map_id, expected[i].map_id) << i;
    EXPECT_EQ(without_init[i].id, expected[i].id) << i;
  }
  // Keyframe ids are consecutive over the whole run: two per initial map, one per keyframe message.
  map::KeyFrameId next = 0;
  for (const auto& entry : port.log) {
    if (entry.kind == 'I') {
      EXPECT_EQ(entry.id, next + 1);
      next += 2;
    } else if (entry.kind == 'K') {
      EXPECT_EQ(entry.id, next);
      next += 1;
    }
  }
  EXPECT_GT(expected.size(), 5u) << "too few keyframes to say much";
  tracker->reset();  // its snapshot goes after the mapping thread has stopped (snapshot_mailbox.h)
}

INSTANTIATE_TEST_SUITE_P(Links, TrackingProtocol, ::testing::Values(1, 2),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return p.param == 1 ? std::string("Synchronous") : std::string("Threaded");
                         });

}  // namespace
}  // namespace attslam::tracking
