// BlockProblem (block_problem.h): the linearisation (the pinhole kernel of linearize_kernel.h, or
// Model::LinearizeScaled), the cost, the back-substitution of the points and the evaluation of a candidate step
// (fused with the candidate's linearisation for the pinhole kernel). Construction and the Schur elimination are in
// block_problem.cc.
#include <algorithm>
#include <cmath>
#include <limits>

#include "kernels/ba/internal/block_problem.h"
#include "kernels/ba/internal/parallel.h"
#include "kernels/ba/internal/reduced_system.h"

namespace attslam::kernels::ba::internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

// The pinhole kernel linearises at x while it sums the cost (the first elimination then only eliminates).
template <class Model, int kC>
double BlockProblem<Model, kC>::Cost() {
  if constexpr (kPinholeKernel) {
    SetLinearizationOutputs();
    std::fill(partial_.begin(), partial_.end(), 0.0);
    exec_.For(NumPoints(), kPointGrain,
              [&](int begin, int end, int slot) { partial_[slot * kPad] += linearize_pinhole_(lin_, begin, end); });
    double cost = 0.0;
    for (int t = 0; t < exec_.num_slots(); ++t) cost += partial_[t * kPad];
    cost *= 0.5;
    linearized_ = true;
    return std::isfinite(cost) ? cost : kInf;
  }
  return TotalCost(cams_, pts_);
}

template <class Model, int kC>
int BlockProblem<Model, kC>::FirstNonFiniteObservation() const {
  for (const ObservationRecord& rec : s_.obs) {
    Eigen::Vector2d r;
    Model::Residual(cams_[rec.camera], pts_[rec.point], Eigen::Vector2d(rec.u, rec.v), &r);
    if (!r.allFinite()) return rec.original;
  }
  return -1;
}

// The pinhole kernel's input at x (the buffers trade places when a linearised candidate is taken).
template <class Model, int kC>
void BlockProblem<Model, kC>::SetLinearizationOutputs() {
  lin_.cameras = packed_cams_.data();
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "points are read as 3 doubles each");
  lin_.points = pts_.empty() ? nullptr : pts_[0].data();
  lin_.jc = jc_.data();
  lin_.jp = jp_.data();
  lin_.r = r_.data();
  lin_.v = v_.data();
  lin_.gp = gp_.data();
}

template <class Model, int kC>
void BlockProblem<Model, kC>::PackCamera(const CameraState& cs, double* d) {
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) d[3 * r + k] = cs.R(r, k);
  }
  for (int i = 0; i < 3; ++i) d[9 + i] = cs.t[i];
  for (int i = 0; i < 4; ++i) d[12 + i] = cs.k[i];
}

// sum rho(s) over the observations of point j at (cams, pts).
template <class Model, int kC>
inline double BlockProblem<Model, kC>::PointCost(const std::vector<CameraState>& cams,
                                                 const std::vector<Eigen::Vector3d>& pts, int j) const {
  double cost = 0.0;
  for (int k = s_.point_begin[j]; k < s_.point_begin[j + 1]; ++k) {
    const ObservationRecord& rec = s_.obs[k];
    Eigen::Vector2d r;
    Model::Residual(cams[rec.camera], pts[j], Eigen::Vector2d(rec.u, rec.v), &r);
    cost += robust_.Rho(rec.info_weight * r.squaredNorm());
  }
  return cost;
}

// 0.5 sum rho(s) at (cams, pts).
template <class Model, int kC>
double BlockProblem<Model, kC>::TotalCost(const std::vector<CameraState>& cams,
                                          const std::vector<Eigen::Vector3d>& pts) {
  std::fill(partial_.begin(), partial_.end(), 0.0);
  exec_.For(NumPoints(), kPointGrain, [&](int begin, int end, int slot) {
    double cost = 0.0;
    for (int j = begin; j < end; ++j) {
      if (role_[j] != kPointSkip) cost += PointCost(cams, pts, j);
    }
    partial_[slot * kPad] += cost;
  });
  double cost = 0.0;
  for (int t = 0; t < exec_.num_slots(); ++t) cost += partial_[t * kPad];
  cost *= 0.5;
  return std::isfinite(cost) ? cost : kInf;
}

template <class Model, int kC>
void BlockProblem<Model, kC>::BackSubstitute(const Eigen::VectorXd& dc) {
  dc_ = dc;
  exec_.For(NumPoints(), kPointGrain, [&](int begin, int end, int) {
    for (int j = begin; j < end; ++j) BackSubstitutePoint(j);
  });
}

// dp_j = -(V_j + D_j)^-1 (g_j + sum_a P_a' (J_a dc_a)) with the weighted blocks of the linearisation.
template <class Model, int kC>
inline void BlockProblem<Model, kC>::BackSubstitutePoint(int j) {
  Eigen::Map<Eigen::Vector3d> dp(&dp_[3 * j]);
  if (!Active(j)) {
    dp.setZero();
    return;
  }
  const int C = s_.cam_dim;
  Eigen::Vector3d acc = Eigen::Map<const Eigen::Vector3d>(&gp_[3 * j]);
  for (int k = s_.point_begin[j]; k < s_.point_begin[j + 1]; ++k) {
    const int blk = obs_block_[k];
    if (blk < 0) continue;
    const Eigen::Vector2d jdc = JcAt(k) * dc_.template segment<kC>(blk * C, C);
    acc.noalias() += JpAt(k).transpose() * jdc;
  }
  dp = -Eigen::Map<const Eigen::Matrix3d>(&vinv_[9 * j]) * acc;
}

template <class Model, int kC>
CandidateEvaluation BlockProblem<Model, kC>::EvaluateStep(const Eigen::VectorXd& dc, bool linearize_candidate) {
  dc_ = dc;
  cand_linearized_ = kPinholeKernel && linearize_candidate;
  const int C = s_.cam_dim;
  for (int blk = 0; blk < static_cast<int>(s_.block_camera.size()); ++blk) {
    const int c = s_.block_camera[blk];
    Model::Plus(cams_[c], dc_.data() + blk * C, &cand_cams_[c]);
    if constexpr (kPinholeKernel) PackCamera(cand_cams_[c], &packed_cand_cams_[c * kPackedPinholeCamera]);
  }
  std::fill(partial_.begin(), partial_.end(), 0.0);
  if constexpr (kPinholeKernel) {
    PinholeEvaluateInput ev;
    ev.point_begin = s_.point_begin.data();
    ev.obs = s_.obs.data();
    ev.obs_block = obs_block_.data();
    ev.point_role = role_.data();
    ev.cameras = packed_cand_cams_.data();
    ev.points = pts_.empty() ? nullptr : pts_[0].data();
    ev.jc = jc_.data();
    ev.jp = jp_.data();
    ev.gp = gp_.data();
    ev.vinv = vinv_.data();
    ev.dpd = dpd_.data();
    ev.dc = dc_.data();
    ev.huber_delta = o_.huber_delta;
    ev.dp = dp_.data();
    ev.cand_points = cand_pts_.empty() ? nullptr : cand_pts_[0].data();
    ev.skip_cost = cand_linearized_;
    // Linearising the candidate: the back-substitution of a chunk, then its linearisation at x + delta into the
    // candidate buffers, whose residuals give the cost.
    PinholeLinearizeInput lin = lin_;
    lin.cameras = packed_cand_cams_.data();
    lin.points = ev.cand_points;
    lin.jc = cand_jc_.data();
    lin.jp = cand_jp_.data();
    lin.r = cand_r_.data();
    lin.v = cand_v_.data();
    lin.gp = cand_gp_.data();
    exec_.For(NumPoints(), kPointGrain, [&](int begin, int end, int slot) {
      for (int chunk = begin; chunk < end; chunk += kPointGrain) {
        const int chunk_end = std::min(end, chunk + kPointGrain);
        const PinholeEvaluateSums sums = evaluate_pinhole_(ev, chunk, chunk_end);
        partial_[slot * kPad] += cand_linearized_ ? linearize_pinhole_(lin, chunk, chunk_end) : sums.cost;
        partial_[slot * kPad + 1] += sums.twice_decrease;
      }
    });
  } else {
    exec_.For(NumPoints(), kPointGrain, [&](int begin, int end, int slot) {
      double cost = 0.0, decrease = 0.0;
      for (int j = begin; j < end; ++j) {
        if (role_[j] == kPointSkip) continue;
        if (Active(j)) {
          BackSubstitutePoint(j);
          const double* dp = &dp_[3 * j];
          cand_pts_[j] = pts_[j] + Eigen::Map<const Eigen::Vector3d>(dp);
          for (int i = 0; i < 3; ++i) decrease += dp[i] * (-gp_[3 * j + i] + dpd_[3 * j + i] * dp[i]);
        }
        cost += PointCost(cand_cams_, cand_pts_, j);
      }
      partial_[slot * kPad] += cost;
      partial_[slot * kPad + 1] += decrease;
    });
  }
  double cost = 0.0, twice_decrease = 0.0;
  for (int t = 0; t < exec_.num_slots(); ++t) {
    cost += partial_[t * kPad];
    twice_decrease += partial_[t * kPad + 1];
  }
  // L(0) - L(d) = -d' g - 0.5 d' H d of the quadratic model. The step solves (H + D) d = -g, so d' H d =
  // -d' g - d' D d and the decrease is 0.5 d' (-g + D d): no pass over the observations (g2o's gain ratio).
  if (s_.dim > 0) twice_decrease += dc_.dot(-rs_.gc() + rs_.damping().cwiseProduct(dc_));
  CandidateEvaluation out;
  cost *= 0.5;
  out.cost = std::isfinite(cost) ? cost : kInf;
  out.model_decrease = 0.5 * twice_decrease;
  return out;
}

// The virtual members and those block_problem.cc calls, for its instantiations (which hold the vtables); the
// per-point helpers are used only here and instantiated (and inlined) where they are called.
#define ATTSLAM_BA_INSTANTIATE(M, C)                                                           \
  template double BlockProblem<M, C>::Cost();                                                  \
  template int BlockProblem<M, C>::FirstNonFiniteObservation() const;                          \
  template void BlockProblem<M, C>::BackSubstitute(const Eigen::VectorXd&);                    \
  template CandidateEvaluation BlockProblem<M, C>::EvaluateStep(const Eigen::VectorXd&, bool); \
  template void BlockProblem<M, C>::SetLinearizationOutputs();                                 \
  template void BlockProblem<M, C>::PackCamera(const CameraState&, double*);
ATTSLAM_BA_FOR_EACH_BLOCK_PROBLEM(ATTSLAM_BA_INSTANTIATE)
#undef ATTSLAM_BA_INSTANTIATE

}  // namespace attslam::kernels::ba::internal
