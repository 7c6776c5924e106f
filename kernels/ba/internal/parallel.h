// A fixed-size TBB arena and a parallel-for that tells the body which per-thread slot it runs in, so that hot
// loops accumulate into per-thread buffers without atomics or locks. Included only by kernels/ba .cc files.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <memory>

#include "kernels/common/status.h"

namespace attslam::kernels::ba::internal {

class ParallelExecutor {
 public:
  explicit ParallelExecutor(int num_threads) : threads_(num_threads < 1 ? 1 : num_threads) {
    if (threads_ > 1) arena_ = std::make_unique<tbb::task_arena>(threads_);
  }

  // Slots are 0 .. num_slots() - 1.
  int num_slots() const { return threads_; }

  // body(begin, end, slot) over [0, n) in ranges of at least `grain` items; serial on one thread.
  template <class Body>
  void For(int n, int grain, const Body& body) const {
    if (n <= 0) return;
    if (arena_ == nullptr || n <= grain) {
      body(0, n, 0);
      return;
    }
    arena_->execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, n, grain), [&](const tbb::blocked_range<int>& r) {
        const int slot = tbb::this_task_arena::current_thread_index();
        ATTSLAM_CHECK(slot >= 0 && slot < threads_);  // always true inside our own arena; a shared slot would race
        body(r.begin(), r.end(), slot);
      });
    });
  }

 private:
  int threads_;
  std::unique_ptr<tbb::task_arena> arena_;
};

}  // namespace attslam::kernels::ba::internal
