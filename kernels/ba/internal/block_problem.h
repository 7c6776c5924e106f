// BlockProblem<Model, kC>: linearisation and per-point Schur elimination with compiled-in block sizes
// (kC = Model::kCamDim: <2,3,6> pinhole, <2,3,9> BAL) or the Eigen::Dynamic fallback (kC = Dynamic), which runs
// the same code with run-time sized Eigen maps. Private to kernels/ba/internal; the solver sees it through
// LinearizedProblem (MakeLinearizedProblem).
//
// Memory: per active observation the weighted residual (2), J_c (2 x C, only for a free camera) and J_p (2 x 3,
// only for a free point), row-major, in the (point, camera) order of Structure::obs; per point V_j, g_j, the
// damped inverse (V_j + D_j)^-1 and its step. No camera-point block matrix is stored: the elimination kernel
// (schur_kernel.h, one build per ISA) forms the per-point terms while the point's Jacobians are hot in cache.
// The big buffers are left uninitialised: every entry is written before it is read.
//
// Linearisation: the pinhole with compiled-in sizes runs the per-ISA kernel of linearize_kernel.h on a packed copy
// of the cameras (refreshed when a step is accepted); BAL and the dynamic fallback run Model::LinearizeScaled.
//
// The members are defined in two files, each instantiating its own for the four <Model, kC> in use:
//   block_problem.cc           construction, the Schur elimination into the reduced system (with the per-point
//                              linearisation of the models without a kernel, which it is fused with), accepting a
//                              step, norms and write-back, MakeLinearizedProblem
//   block_problem_evaluate.cc  the kernel linearisation and cost, back-substitution and the candidate's evaluation
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <type_traits>
#include <vector>

#include "kernels/ba/camera_models.h"
#include "kernels/ba/internal/linearize_kernel.h"
#include "kernels/ba/internal/linearized_problem.h"
#include "kernels/ba/internal/schur_kernel.h"
#include "kernels/ba/internal/structure.h"

namespace attslam::kernels::ba::internal {

inline constexpr int kPointGrain = 64;  // points per parallel task

template <class Model, int kC>
class BlockProblem final : public LinearizedProblem {
 public:
  static constexpr int kStored = Model::kCamDim;  // what Model writes; kC reads it (== kStored or Dynamic)
  static constexpr bool kPinholeKernel = std::is_same_v<Model, PinholeModel> && kC == 6;
  using Jc = Eigen::Matrix<double, 2, kC, Eigen::RowMajor>;
  using Jp = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;

  // block_problem.cc
  BlockProblem(const Problem& p, Workspace* ws, const SolverOptions& o, const ParallelExecutor& exec, ReducedSystem* rs,
               bool marginal_mode, SchurEliminateFn kernel, LinearizePinholeFn linearize_pinhole,
               EvaluatePinholeFn evaluate_pinhole);
  Status LinearizeAndEliminate(double radius) override { return RunElimination(radius, true); }
  Status Eliminate(double radius) override { return RunElimination(radius, false); }
  void AcceptCandidate() override;
  double GradientMaxNorm() const override;
  double StepNorm() const override;
  double ParameterNorm() const override;
  void WriteBack(Problem* p) const override;
  Eigen::VectorXd FullStep() const override;
  bool fixed_block_sizes() const override { return kC != Eigen::Dynamic; }

  // block_problem_evaluate.cc
  // The pinhole kernel linearises at x while it sums the cost (the first elimination then only eliminates).
  double Cost() override;
  int FirstNonFiniteObservation() const override;
  void BackSubstitute(const Eigen::VectorXd& dc) override;
  CandidateEvaluation EvaluateStep(const Eigen::VectorXd& dc, bool linearize_candidate) override;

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
  // Eliminated (free, observed, and in marginal mode seen at least twice): it has a step.
  bool Active(int j) const { return role_[j] == kPointEliminate; }
  Eigen::Map<const Jc> JcAt(int k) const { return Eigen::Map<const Jc>(&jc_[k * 2 * kStored], 2, s_.cam_dim); }
  Eigen::Map<const Jp> JpAt(int k) const { return Eigen::Map<const Jp>(&jp_[6 * k]); }

  // block_problem.cc: linearises (if asked and not done yet) and eliminates the points into the reduced system.
  Status RunElimination(double radius, bool linearize);
  // Weighted residual and Jacobians of the observations of point j; V_j and g_j (no linearisation kernel).
  void LinearizePoint(int j);

  // block_problem_evaluate.cc
  // The pinhole kernel's input at x (the buffers trade places when a linearised candidate is taken).
  void SetLinearizationOutputs();
  static void PackCamera(const CameraState& cs, double* d);
  // sum rho(s) over the observations of point j at (cams, pts).
  double PointCost(const std::vector<CameraState>& cams, const std::vector<Eigen::Vector3d>& pts, int j) const;
  // 0.5 sum rho(s) at (cams, pts).
  double TotalCost(const std::vector<CameraState>& cams, const std::vector<Eigen::Vector3d>& pts);
  // dp_j = -(V_j + D_j)^-1 (g_j + sum_a P_a' (J_a dc_a)) with the weighted blocks of the linearisation.
  void BackSubstitutePoint(int j);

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

// Lists the four instantiations in use, for the explicit instantiations at the end of each .cc file.
#define ATTSLAM_BA_FOR_EACH_BLOCK_PROBLEM(X) \
  X(PinholeModel, 6)                         \
  X(BalModel, 9)                             \
  X(PinholeModel, Eigen::Dynamic)            \
  X(BalModel, Eigen::Dynamic)

}  // namespace attslam::kernels::ba::internal
