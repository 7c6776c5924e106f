// Storage that one BundleAdjuster reuses across solves: the structure, the per-observation Jacobians, the
// per-point blocks and the per-thread reduced systems. Reusing it keeps a mapping thread that runs one local BA
// after another from faulting fresh pages in every solve (several milliseconds per solve in a VM).
#pragma once

#include <memory>
#include <vector>

#include "kernels/ba/internal/parallel.h"
#include "kernels/ba/internal/reduced_system.h"
#include "kernels/ba/internal/structure.h"

namespace attslam::kernels::ba::internal {

struct Workspace {
  Structure structure;
  std::vector<double> jc, jp, r;             // per observation
  std::vector<double> v, gp, vinv, dpd, dp;  // per point
  // The pinhole kernel's linearisation at the candidate (made while evaluating it, swapped in when it is taken).
  std::vector<double> cand_jc, cand_jp, cand_r, cand_v, cand_gp;
  std::vector<ReducedSystem::Slot> slots;  // per worker thread
  std::unique_ptr<ParallelExecutor> exec;

  const ParallelExecutor& Executor(int num_threads) {
    if (exec == nullptr || exec->num_slots() != num_threads) exec = std::make_unique<ParallelExecutor>(num_threads);
    return *exec;
  }
};

}  // namespace attslam::kernels::ba::internal
