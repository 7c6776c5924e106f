// Tracking allocates nothing per frame once warmed up: on a frame that makes no keyframe and follows one that
// made none (so no new snapshot arrives), Track() must not call operator new; nor with the trace on (its ring is
// allocated when the System is made).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <vector>

#include "runtime/core/camera.h"
#include "runtime/io/sequence.h"
#include "runtime/slam/system.h"
#include "runtime/synth/synthesize.h"
#include "tests/support/allocation_counter.h"

namespace attslam::slam {
namespace {

namespace fs = std::filesystem;
using Counter = attslam::testing::AllocationCounter;

void ExpectWarmFramesWithoutKeyFramesDoNotAllocate(trace::Recorder* trace) {
  const fs::path dir = fs::temp_directory_path() / ("attslam_alloc_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  synth::SynthOptions so;
  so.out = dir / "sequence";
  so.duration_s = 8.0;
  ASSERT_TRUE(synth::Synthesize(so).ok());
  Result<io::Sequence> seq = io::OpenSequence(so.out);
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  Result<Camera> camera = Camera::Create(seq->camera);
  ASSERT_TRUE(camera.ok());
  std::vector<cv::Mat> images;
  for (std::size_t i = 0; i < seq->frames.size(); ++i) images.push_back(seq->LoadImage(i).value());

  SystemOptions options;
  options.threads = 1;
  Result<std::unique_ptr<System>> system = System::Create(options, *camera, trace);
  ASSERT_TRUE(system.ok()) << system.status().ToString();
  int checked = 0, allocating = 0;
  long keyframe_allocations = 0;  // keyframes do allocate (their KeyFrameData): proves the counter counts
  bool previous_keyframe = true;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const bool warm = i >= 40;  // buffers have grown to their working size
    Counter::Reset();
    Counter::Arm(warm);
    Result<tracking::FrameResult> r =
        (*system)->ProcessFrame(images[i], static_cast<std::int64_t>(i), seq->frames[i].t_ns);
    Counter::Arm(false);
    ASSERT_TRUE(r.ok());
    if (warm && r->tracked && !r->keyframe && !previous_keyframe) {
      ++checked;
      if (Counter::Count() != 0) {
        ++allocating;
        ADD_FAILURE() << "frame " << i << ": " << Counter::Count() << " allocations";
      }
    }
    if (warm && r->keyframe) keyframe_allocations += Counter::Count();
    previous_keyframe = r->keyframe;
  }
  EXPECT_GE(checked, 50);
  EXPECT_EQ(allocating, 0);
  EXPECT_GT(keyframe_allocations, 0);
  (*system)->Finish();
  fs::remove_all(dir);
}

TEST(TrackingAllocation, WarmFramesWithoutKeyFramesDoNotAllocate) {
  ExpectWarmFramesWithoutKeyFramesDoNotAllocate(nullptr);
}

TEST(TrackingAllocation, WarmFramesWithoutKeyFramesDoNotAllocateWithTheTraceOn) {
  trace::Recorder recorder;
  ExpectWarmFramesWithoutKeyFramesDoNotAllocate(&recorder);
  ASSERT_EQ(recorder.tracks().size(), 1u);
  EXPECT_GT(recorder.tracks()[0]->recorded(), 1000u);  // it did record: ~10 slices per frame
  EXPECT_EQ(recorder.tracks()[0]->overwritten(), 0u);
}

}  // namespace
}  // namespace attslam::slam
