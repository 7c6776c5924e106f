// BlockProblem (block_problem.h): construction, the Schur elimination of the points into the reduced camera
// system (fused with the linearisation when it is due), taking an evaluated candidate, the norms the LM loop tests
// and the write-back; MakeLinearizedProblem. The linearisation and evaluation members are in
// block_problem_evaluate.cc.
#include "kernels/ba/internal/block_problem.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <string>

#include "kernels/ba/internal/parallel.h"
#include "kernels/ba/internal/reduced_system.h"
#include "kernels/ba/internal/workspace.h"

namespace attslam::kernels::ba::internal {

template <class Model, int kC>
BlockProblem<Model, kC>::BlockProblem(const Problem& p, Workspace* ws, const SolverOptions& o,
                                      const ParallelExecutor& exec, ReducedSystem* rs, bool marginal_mode,
                                      SchurEliminateFn kernel, LinearizePinholeFn linearize_pinhole,
                                      EvaluatePinholeFn evaluate_pinhole)
    : s_(ws->structure),
      o_(o),
      exec_(exec),
      rs_(*rs),
      robust_{o.huber_delta},
      marginal_mode_(marginal_mode),
      kernel_(kernel),
      linearize_pinhole_(linearize_pinhole),
      evaluate_pinhole_(evaluate_pinhole),
      jc_(ws->jc),
      jp_(ws->jp),
      r_(ws->r),
      v_(ws->v),
      gp_(ws->gp),
      vinv_(ws->vinv),
      dpd_(ws->dpd),
      dp_(ws->dp),
      cand_jc_(ws->cand_jc),
      cand_jp_(ws->cand_jp),
      cand_r_(ws->cand_r),
      cand_v_(ws->cand_v),
      cand_gp_(ws->cand_gp) {
  const Structure& s = s_;
  cams_.reserve(p.cameras.size());
  for (const Camera& c : p.cameras) cams_.push_back(CameraState::From(c));
  pts_.reserve(p.points.size());
  for (const Point& pt : p.points) pts_.push_back(pt.p_w);
  cand_cams_ = cams_;
  cand_pts_ = pts_;
  const std::size_t n_obs = s.obs.size(), n_pts = p.points.size();
  // Grow-only (vector::resize zero-fills only new entries); every entry is written before it is read.
  Grow(&jc_, n_obs * 2 * kStored);
  Grow(&jp_, n_obs * 6);
  Grow(&r_, n_obs * 2);
  Grow(&v_, n_pts * 9);
  Grow(&gp_, n_pts * 3);
  Grow(&vinv_, n_pts * 9);
  Grow(&dpd_, n_pts * 3);
  Grow(&dp_, n_pts * 3);
  if constexpr (kPinholeKernel) {
    Grow(&cand_jc_, n_obs * 2 * kStored);
    Grow(&cand_jp_, n_obs * 6);
    Grow(&cand_r_, n_obs * 2);
    Grow(&cand_v_, n_pts * 9);
    Grow(&cand_gp_, n_pts * 3);
  }
  dc_ = Eigen::VectorXd::Zero(s.dim);
  obs_block_.resize(n_obs);
  for (std::size_t k = 0; k < n_obs; ++k) obs_block_[k] = s.cam_block[s.obs[k].camera];
  role_.resize(n_pts);
  for (std::size_t j = 0; j < n_pts; ++j) {
    const int views = s.point_begin[j + 1] - s.point_begin[j];
    if (views == 0) {
      role_[j] = kPointSkip;
    } else if (!s.point_free[j]) {
      role_[j] = kPointFixed;
    } else {
      role_[j] = marginal_mode && views < 2 ? kPointSkip : kPointEliminate;
    }
  }
  scratch_.resize(exec.num_slots());
  for (Scratch& sc : scratch_) {
    sc.g.assign(static_cast<std::size_t>(s.max_obs_per_point) * kSchurScratchPerObservation, 0.0);
    sc.index.assign(static_cast<std::size_t>(s.max_obs_per_point) * 2, 0);
  }
  partial_.assign(static_cast<std::size_t>(exec.num_slots()) * kPad, 0.0);
  if constexpr (kPinholeKernel) {
    packed_cams_.resize(cams_.size() * kPackedPinholeCamera);
    for (int c = 0; c < static_cast<int>(cams_.size()); ++c) {
      PackCamera(cams_[c], &packed_cams_[c * kPackedPinholeCamera]);
    }
    packed_cand_cams_ = packed_cams_;
    lin_.point_begin = s.point_begin.data();
    lin_.obs = s.obs.data();
    lin_.obs_block = obs_block_.data();
    lin_.point_role = role_.data();
    lin_.huber_delta = o.huber_delta;
  }
}

// Weighted residual and Jacobians of the observations of point j; V_j and g_j (the models without a
// linearisation kernel), here next to the elimination it is fused with.
template <class Model, int kC>
inline void BlockProblem<Model, kC>::LinearizePoint(int j) {
  if (role_[j] == kPointSkip) return;
  const bool pfree = Active(j);
  double v00 = 0, v01 = 0, v02 = 0, v11 = 0, v12 = 0, v22 = 0, g0 = 0, g1 = 0, g2 = 0;
  for (int k = s_.point_begin[j]; k < s_.point_begin[j + 1]; ++k) {
    const ObservationRecord& rec = s_.obs[k];
    double* jp = pfree ? &jp_[6 * k] : nullptr;
    double sw = 0.0;
    // sw = sqrt(w info rho'(s)), chosen from the residual inside the model, which scales its Jacobians by it.
    const auto weight = [&](const Eigen::Vector2d& r) {
      sw = rec.sqrt_info_weight * robust_.SqrtWeight(rec.info_weight * r.squaredNorm());
      return sw;
    };
    Eigen::Vector2d r;
    Model::LinearizeScaled(cams_[rec.camera], pts_[j], Eigen::Vector2d(rec.u, rec.v), weight, &r,
                           obs_block_[k] >= 0 ? &jc_[k * 2 * kStored] : nullptr, jp);
    const double r0 = sw * r.x(), r1 = sw * r.y();
    r_[2 * k] = r0;
    r_[2 * k + 1] = r1;
    if (jp != nullptr) {  // V += P' P, g += P' r (P rows jp[0..2], jp[3..5])
      v00 += jp[0] * jp[0] + jp[3] * jp[3];
      v01 += jp[0] * jp[1] + jp[3] * jp[4];
      v02 += jp[0] * jp[2] + jp[3] * jp[5];
      v11 += jp[1] * jp[1] + jp[4] * jp[4];
      v12 += jp[1] * jp[2] + jp[4] * jp[5];
      v22 += jp[2] * jp[2] + jp[5] * jp[5];
      g0 += jp[0] * r0 + jp[3] * r1;
      g1 += jp[1] * r0 + jp[4] * r1;
      g2 += jp[2] * r0 + jp[5] * r1;
    }
  }
  double* V = &v_[9 * j];
  V[0] = v00, V[1] = v01, V[2] = v02, V[3] = v01, V[4] = v11, V[5] = v12, V[6] = v02, V[7] = v12, V[8] = v22;
  gp_[3 * j] = g0, gp_[3 * j + 1] = g1, gp_[3 * j + 2] = g2;
}

template <class Model, int kC>
Status BlockProblem<Model, kC>::RunElimination(double radius, bool linearize) {
  rs_.ZeroSlots();
  // Already linearised at x by Cost() or, after a step, when the accepted candidate was evaluated.
  if (linearized_) linearize = false;
  linearized_ = true;
  if constexpr (kPinholeKernel) SetLinearizationOutputs();
  SchurInput in;
  in.cam_dim = s_.cam_dim;
  in.point_begin = s_.point_begin.data();
  in.obs_block = obs_block_.data();
  in.point_role = role_.data();
  in.jc = jc_.data();
  in.jp = jp_.data();
  in.r = r_.data();
  in.v = v_.data();
  in.gp = gp_.data();
  in.inv_radius = 1.0 / radius;
  in.min_diagonal = o_.min_lm_diagonal;
  in.max_diagonal = o_.max_lm_diagonal;
  in.dense = s_.dense;
  in.ld = s_.ld;
  in.diag_offset = s_.diag_offset.data();
  in.pair_begin = s_.pair_begin.data();
  in.pair_offset = s_.pair_offset.data();
  std::atomic<int> bad_point{-1};
  exec_.For(NumPoints(), kPointGrain, [&](int begin, int end, int slot) {
    ReducedSystem::Slot& sl = rs_.slot(slot);
    SchurOutput out;
    out.values = sl.values.data();
    out.wq = sl.wq.data();
    out.gc = sl.gc.data();
    out.u_diag = sl.u_diag.data();
    out.vinv = vinv_.data();
    out.dpd = dpd_.data();
    out.scratch = scratch_[slot].g.data();
    out.scratch_index = scratch_[slot].index.data();
    // Chunks of kPointGrain points: the Jacobians just written are still in L1/L2 when eliminated (a serial
    // run gets the whole range at once).
    for (int chunk = begin; chunk < end; chunk += kPointGrain) {
      const int chunk_end = std::min(end, chunk + kPointGrain);
      if (linearize) {
        if constexpr (kPinholeKernel) {
          linearize_pinhole_(lin_, chunk, chunk_end);
        } else {
          for (int j = chunk; j < chunk_end; ++j) LinearizePoint(j);
        }
      }
      const int bad = kernel_(in, chunk, chunk_end, out);
      if (bad >= 0) bad_point.store(bad, std::memory_order_relaxed);
    }
  });
  rs_.Combine(exec_, radius, o_.min_lm_diagonal, o_.max_lm_diagonal);
  if (bad_point.load() >= 0) {
    return Status::Numerical("the 3x3 information block of point " + std::to_string(bad_point.load()) +
                             " is not positive definite (its observations do not fix it)");
  }
  return Status::Ok();
}

template <class Model, int kC>
void BlockProblem<Model, kC>::AcceptCandidate() {
  // Fixed cameras and points are equal in both copies; the free ones of the new candidate are rewritten.
  std::swap(cams_, cand_cams_);
  std::swap(pts_, cand_pts_);
  if constexpr (kPinholeKernel) {
    std::swap(packed_cams_, packed_cand_cams_);
    if (cand_linearized_) {  // the workspace's buffers trade contents (no copy)
      jc_.swap(cand_jc_);
      jp_.swap(cand_jp_);
      r_.swap(cand_r_);
      v_.swap(cand_v_);
      gp_.swap(cand_gp_);
    }
  }
  linearized_ = cand_linearized_;
}

template <class Model, int kC>
double BlockProblem<Model, kC>::GradientMaxNorm() const {
  double m = rs_.dim() > 0 ? rs_.gc().cwiseAbs().maxCoeff() : 0.0;
  for (int j = 0; j < NumPoints(); ++j) {
    if (!Active(j)) continue;
    for (int i = 0; i < 3; ++i) m = std::max(m, std::abs(gp_[3 * j + i]));
  }
  return m;
}

template <class Model, int kC>
double BlockProblem<Model, kC>::StepNorm() const {
  double n2 = dc_.squaredNorm();
  for (int j = 0; j < NumPoints(); ++j) {
    if (Active(j)) n2 += Eigen::Map<const Eigen::Vector3d>(&dp_[3 * j]).squaredNorm();
  }
  return std::sqrt(n2);
}

template <class Model, int kC>
double BlockProblem<Model, kC>::ParameterNorm() const {
  double n2 = 0.0;
  for (int c : s_.block_camera) {
    n2 += LogSO3(cams_[c].q).squaredNorm() + cams_[c].t.squaredNorm();
    if (s_.model == CameraModel::kBal)
      n2 += cams_[c].k[0] * cams_[c].k[0] + cams_[c].k[1] * cams_[c].k[1] + cams_[c].k[2] * cams_[c].k[2];
  }
  for (int j = 0; j < NumPoints(); ++j) {
    if (Active(j)) n2 += pts_[j].squaredNorm();
  }
  return std::sqrt(n2);
}

template <class Model, int kC>
void BlockProblem<Model, kC>::WriteBack(Problem* p) const {
  for (int c : s_.block_camera) cams_[c].WriteTo(&p->cameras[c]);
  for (int j = 0; j < NumPoints(); ++j) {
    if (Active(j)) p->points[j].p_w = pts_[j];
  }
}

template <class Model, int kC>
Eigen::VectorXd BlockProblem<Model, kC>::FullStep() const {
  int active = 0;
  for (int j = 0; j < NumPoints(); ++j) active += Active(j) ? 1 : 0;
  Eigen::VectorXd x(s_.dim + 3 * active);
  x.head(s_.dim) = dc_;
  int o = s_.dim;
  for (int j = 0; j < NumPoints(); ++j) {
    if (!Active(j)) continue;
    x.segment<3>(o) = Eigen::Map<const Eigen::Vector3d>(&dp_[3 * j]);
    o += 3;
  }
  return x;
}

#define ATTSLAM_BA_INSTANTIATE(M, C) template class BlockProblem<M, C>;
ATTSLAM_BA_FOR_EACH_BLOCK_PROBLEM(ATTSLAM_BA_INSTANTIATE)
#undef ATTSLAM_BA_INSTANTIATE

namespace {

template <class Model>
std::unique_ptr<LinearizedProblem> Make(const Problem& p, Workspace* ws, const SolverOptions& o,
                                        const ParallelExecutor& exec, ReducedSystem* rs, bool marginal_mode,
                                        const SchurKernels& kernels) {
  if (o.force_dynamic_block_sizes) {
    ATTSLAM_CHECK(ws->structure.cam_dim <= 16);  // the dynamic kernel's stack buffers (kMaxDynamicCameraDim)
    return std::make_unique<BlockProblem<Model, Eigen::Dynamic>>(p, ws, o, exec, rs, marginal_mode, kernels.dynamic,
                                                                 kernels.linearize_pinhole, kernels.evaluate_pinhole);
  }
  const SchurEliminateFn fixed = Model::kCamDim == 6 ? kernels.c6 : kernels.c9;
  return std::make_unique<BlockProblem<Model, Model::kCamDim>>(p, ws, o, exec, rs, marginal_mode, fixed,
                                                               kernels.linearize_pinhole, kernels.evaluate_pinhole);
}

}  // namespace

std::unique_ptr<LinearizedProblem> MakeLinearizedProblem(const Problem& problem, Workspace* workspace,
                                                         const SolverOptions& options, const ParallelExecutor& exec,
                                                         ReducedSystem* system, bool marginal_mode,
                                                         const SchurKernels& kernels) {
  switch (problem.model) {
    case CameraModel::kPinhole:
      return Make<PinholeModel>(problem, workspace, options, exec, system, marginal_mode, kernels);
    case CameraModel::kBal:
      return Make<BalModel>(problem, workspace, options, exec, system, marginal_mode, kernels);
  }
  return nullptr;
}

}  // namespace attslam::kernels::ba::internal
