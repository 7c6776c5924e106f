// BlockProblem<Model, kC>: linearisation and per-point Schur elimination with compiled-in block sizes
// (kC = Model::kCamDim: <2,3,6> pinhole, <2,3,9> BAL) or the Eigen::Dynamic fallback (kC = Dynamic), which runs
// the same code with run-time sized Eigen maps.
//
// Memory: per active observation the weighted residual (2), J_c (2 x C, only for a free camera) and J_p (2 x 3,
// only for a free point), row-major, in the (point, camera) order of Structure::obs; per point V_j, g_j, the
// damped inverse (V_j + D_j)^-1 and its step. No camera-point block matrix is stored: the elimination kernel
// (schur_kernel.h, one build per ISA) forms the per-point terms while the point's Jacobians are hot in cache.
// The big buffers are left uninitialised: every entry is written before it is read.
//
// Linearisation: the pinhole with compiled-in sizes runs the per-ISA kernel of linearize_kernel.h on a packed copy
// of the cameras (refreshed when a step is accepted); BAL and the dynamic fallback run Model::LinearizeScaled.
#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>

#include "kernels/ba/camera_models.h"
#include "kernels/ba/internal/linearize_kernel.h"
#include "kernels/ba/internal/linearized_problem.h"
#include "kernels/ba/internal/parallel.h"
#include "kernels/ba/internal/reduced_system.h"
#include "kernels/ba/internal/schur_kernel.h"
#include "kernels/ba/internal/structure.h"
#include "kernels/ba/internal/workspace.h"

namespace attslam::kernels::ba::internal {
namespace {

constexpr int kPointGrain = 64;  // points per parallel task
constexpr double kInf = std::numeric_limits<double>::infinity();

template <class Model, int kC>
class BlockProblem final : public LinearizedProblem {
 public:
  static constexpr int kStored = Model::kCamDim;  // what Model writes; kC reads it (== kStored or Dynamic)
  static constexpr bool kPinholeKernel = std::is_same_v<Model, PinholeModel> && kC == 6;
  using Jc = Eigen::Matrix<double, 2, kC, Eigen::RowMajor>;
  using Jp = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;

  BlockProblem(const Problem& p, Workspace* ws, const SolverOptions& o, const ParallelExecutor& exec, ReducedSystem* rs,
               bool marginal_mode, SchurEliminateFn kernel, LinearizePinholeFn linearize_pinhole,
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

  // The pinhole kernel linearises at x while it sums the cost (the first elimination then only eliminates).
  double Cost() override {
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

  int FirstNonFiniteObservation() const override {
    for (const ObservationRecord& rec : s_.obs) {
      Eigen::Vector2d r;
      Model::Residual(cams_[rec.camera], pts_[rec.point], Eigen::Vector2d(rec.u, rec.v), &r);
      if (!r.allFinite()) return rec.original;
    }
    return -1;
  }

  Status LinearizeAndEliminate(double radius) override { return RunElimination(radius, true); }
  Status Eliminate(double radius) override { return RunElimination(radius, false); }

  void BackSubstitute(const Eigen::VectorXd& dc) override {
    dc_ = dc;
    exec_.For(NumPoints(), kPointGrain, [&](int begin, int end, int) {
      for (int j = begin; j < end; ++j) BackSubstitutePoint(j);
    });
  }

  CandidateEvaluation EvaluateStep(const Eigen::VectorXd& dc, bool linearize_candidate) override {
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

  void AcceptCandidate() override {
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

  double GradientMaxNorm() const override {
    double m = rs_.dim() > 0 ? rs_.gc().cwiseAbs().maxCoeff() : 0.0;
    for (int j = 0; j < NumPoints(); ++j) {
      if (!Active(j)) continue;
      for (int i = 0; i < 3; ++i) m = std::max(m, std::abs(gp_[3 * j + i]));
    }
    return m;
  }

  double StepNorm() const override {
    double n2 = dc_.squaredNorm();
    for (int j = 0; j < NumPoints(); ++j) {
      if (Active(j)) n2 += Eigen::Map<const Eigen::Vector3d>(&dp_[3 * j]).squaredNorm();
    }
    return std::sqrt(n2);
  }

  double ParameterNorm() const override {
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

  void WriteBack(Problem* p) const override {
    for (int c : s_.block_camera) cams_[c].WriteTo(&p->cameras[c]);
    for (int j = 0; j < NumPoints(); ++j) {
      if (Active(j)) p->points[j].p_w = pts_[j];
    }
  }

  Eigen::VectorXd FullStep() const override {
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

  bool fixed_block_sizes() const override { return kC != Eigen::Dynamic; }

 private:
  static constexpr int kPad = 8;  // doubles between per-slot partial sums (no false sharing)
  struct Scratch {
    std::vector<double> g;  // G_a = P_a (V + D)^-1 of the point's free-camera observations
    std::vector<int> index;
  };

  int NumPoints() const { return static_cast<int>(pts_.size()); }
  // Never shrinks: a smaller solve between two larger ones would otherwise zero-fill the regrown tail again.
  static void Grow(std::vector<double>* v, std::size_t n) {
    if (v->size() < n) v->resize(n);
  }
  // The pinhole kernel's input at x (the buffers trade places when a linearised candidate is taken).
  void SetLinearizationOutputs() {
    lin_.cameras = packed_cams_.data();
    static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "points are read as 3 doubles each");
    lin_.points = pts_.empty() ? nullptr : pts_[0].data();
    lin_.jc = jc_.data();
    lin_.jp = jp_.data();
    lin_.r = r_.data();
    lin_.v = v_.data();
    lin_.gp = gp_.data();
  }
  static void PackCamera(const CameraState& cs, double* d) {
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) d[3 * r + k] = cs.R(r, k);
    }
    for (int i = 0; i < 3; ++i) d[9 + i] = cs.t[i];
    for (int i = 0; i < 4; ++i) d[12 + i] = cs.k[i];
  }
  // Eliminated (free, observed, and in marginal mode seen at least twice): it has a step.
  bool Active(int j) const { return role_[j] == kPointEliminate; }
  Eigen::Map<const Jc> JcAt(int k) const { return Eigen::Map<const Jc>(&jc_[k * 2 * kStored], 2, s_.cam_dim); }
  Eigen::Map<const Jp> JpAt(int k) const { return Eigen::Map<const Jp>(&jp_[6 * k]); }
  Eigen::Map<const Eigen::Vector2d> RAt(int k) const { return Eigen::Map<const Eigen::Vector2d>(&r_[2 * k]); }

  // sum rho(s) over the observations of point j at (cams, pts).
  double PointCost(const std::vector<CameraState>& cams, const std::vector<Eigen::Vector3d>& pts, int j) const {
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
  double TotalCost(const std::vector<CameraState>& cams, const std::vector<Eigen::Vector3d>& pts) {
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

  // dp_j = -(V_j + D_j)^-1 (g_j + sum_a P_a' (J_a dc_a)) with the weighted blocks of the linearisation.
  void BackSubstitutePoint(int j) {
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

  // Weighted residual and Jacobians of the observations of point j; V_j and g_j.
  void LinearizePoint(int j) {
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

  Status RunElimination(double radius, bool linearize) {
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

  const Structure& s_;
  const SolverOptions& o_;
  const ParallelExecutor& exec_;
  ReducedSystem& rs_;
  Robust robust_;
  bool marginal_mode_;
  SchurEliminateFn kernel_;
  LinearizePinholeFn linearize_pinhole_;
  EvaluatePinholeFn evaluate_pinhole_;
  std::vector<CameraState> cams_, cand_cams_;
  std::vector<Eigen::Vector3d> pts_, cand_pts_;
  std::vector<double>& jc_;
  std::vector<double>& jp_;
  std::vector<double>& r_;
  std::vector<double>& v_;
  std::vector<double>& gp_;
  std::vector<double>& vinv_;
  std::vector<double>& dpd_;
  std::vector<double>& dp_;
  std::vector<double>& cand_jc_;  // pinhole kernels: the linearisation at the candidate
  std::vector<double>& cand_jp_;
  std::vector<double>& cand_r_;
  std::vector<double>& cand_v_;
  std::vector<double>& cand_gp_;
  bool cand_linearized_ = false;  // EvaluateStep linearised the candidate into cand_*
  bool linearized_ = false;       // jc_ ... gp_ hold the linearisation at x
  std::vector<int> obs_block_;
  std::vector<char> role_;
  Eigen::VectorXd dc_;
  std::vector<Scratch> scratch_;
  std::vector<double> partial_;
  std::vector<double> packed_cams_, packed_cand_cams_;  // pinhole kernels: cams_ / cand_cams_, packed
  PinholeLinearizeInput lin_;
};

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
