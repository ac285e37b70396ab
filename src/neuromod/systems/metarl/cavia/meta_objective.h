// CAVIA's and MAML's inner step and TRPO meta-objective on the hand-differentiated engine
// (thesis §4.3.2 Eqs. 4.2–4.3, §4.5.1, Table 4.2; cavia 91f093a `rl/metalearner.py`: `adapt`,
// `surrogate_loss`, `kl_divergence`, `hessian_vector_product`).
//
// Inner step (per task, from the pre-update rows at θ): CAVIA φ' = φ − α ∇_φ L_in(θ, φ) with φ = 0,
// on the context only; MAML θ' = θ − α ∇_θ L_in(θ). The meta-objective differentiates through it
// (second order, as the reference always does for the meta-update):
//   L(θ)  = Σ_i Σ_r c'_r exp(log π(a_r | o_r; θ, φ'_i(θ)) − log π_old)      (θ'_i(θ) for MAML)
//   KL(θ) = Σ_i Σ_r κ_r KL(π(·; θ, φ'_i(θ)) ‖ π_old)
//   ∇L    = J_θᵀ δ + (∂φ'/∂θ)ᵀ u with ∂φ'/∂θᵀ u = −α D_u ∇_θ L_in  (MAML: (I − α H_in) ∇_θ' L)
//   H v   = Jᵀ F J v  — the KL's Hessian at θ_old, exact because ∂KL/∂π vanishes there — with
//           J v = J_θ v + J_φ (−α D_v ∇_φ L_in), every D_· one forward-over-reverse pass.
// The reference computes the same Hessian-vector product by double backpropagation through the
// whole inner adaptation; `HvpMode::kFiniteDifference` is the thesis text's variant (§4.5.1):
// (∇KL(θ + εv) − ∇KL(θ − εv)) / 2ε with ε = 1e-5 / (‖θ‖ + 1e-8) (rllab's FiniteDifferenceHvp).
// Activations at θ_old are computed once per step and reused by every product.
//
// Threads: the meta-batch's tasks are split into a fixed number of lanes (kTaskLanes contiguous
// blocks, whatever the thread count); each lane accumulates its tasks in order into its own
// buffer and the lanes are summed in lane order, so `threads` 1, 2, ... give the same bits, and
// so do MPI ranks that split the lanes between them (`mpirun -np K neuromod run metarl-…`).
#ifndef NEUROMOD_SYSTEMS_METARL_CAVIA_META_OBJECTIVE_H_
#define NEUROMOD_SYSTEMS_METARL_CAVIA_META_OBJECTIVE_H_

#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "neuromod/core/parallel.h"
#include "neuromod/evolution/communicator.h"
#include "neuromod/rl/trpo.h"
#include "neuromod/systems/metarl/cavia/task_pass.h"
#include "neuromod/systems/metarl/engine/mlp_engine.h"
#include "neuromod/systems/metarl/engine/policy_head.h"

namespace neuromod::metarl {

enum class MetaAlgorithm { kCavia, kMaml };
MetaAlgorithm ParseMetaAlgorithm(const std::string& name);  // "cavia" | "maml"
std::string MetaAlgorithmName(MetaAlgorithm algorithm);

enum class HvpMode { kExact, kFiniteDifference };
// How CAVIA's mixed second derivatives ∂φ'/∂θ enter the products: `kExplicit` forms the Jacobian
// ∂φ'_i/∂θ [context_dim × P] of every task once per step (context_dim forward-over-reverse passes)
// so that each product needs only matrix–vector products with it; `kOperator` applies it with two
// forward-over-reverse passes per product; `kAuto` picks the cheaper of the two within a memory
// budget (the Jacobians of all tasks ≤ 256 MB). The results are the same up to rounding.
// `kShared` (CAVIA, when every task's pre-update context is the same — zero in meta-training):
// the pre-update rows of all tasks differ only in their coefficients, so the rows are merged into
// one set of distinct (observation, action) rows at θ_old and every product applies the mixed
// term for all tasks in two passes over that set (per-row context tangents, mlp_engine.h);
// `kAuto` picks it when the merged set has at most half the rows of the tasks' own.
enum class MixedTerm { kAuto, kExplicit, kOperator, kShared };
MixedTerm ParseMixedTerm(const std::string& name);  // "auto" | "explicit" | "operator" | "shared"
std::string MixedTermName(MixedTerm mode);
HvpMode ParseHvpMode(const std::string& name);  // "exact" | "finite-difference"
std::string HvpModeName(HvpMode mode);

struct MetaObjectiveOptions {
  MetaAlgorithm algorithm = MetaAlgorithm::kCavia;
  double fast_lr = 0.5;
  HvpMode hvp = HvpMode::kExact;
  double finite_difference_eps = 1e-5;
  MixedTerm mixed_term = MixedTerm::kAuto;
  int hessian_products = 10;  // per TRPO step, for kAuto's cost comparison
  int threads = 1;            // compute threads over the task lanes (results do not depend on it)
  // The KL's Fisher products depend on a post-update row's observation only (the old policy's
  // output distribution there and J v), not on its action: `kAuto`/`kOn` merge each task's
  // post-update rows by observation (κ summed) for the products when that removes at least a
  // tenth (kAuto) or any (kOn) of them; `kOff` keeps the (observation, action) rows.
  RowDedup kl_rows = RowDedup::kAuto;
  // MPI ranks (mpirun): each rank computes a contiguous block of the lanes, the lanes' sums are
  // gathered to every rank and added in lane order — the same bits as one process. Every rank
  // holds every task's data (sampling and inner steps are repeated on each rank). Null: one
  // process.
  evolution::Communicator* comm = nullptr;
};

// Contiguous blocks of the meta-batch's tasks, each accumulated on its own (see above).
inline constexpr int kTaskLanes = 4;

// Scratch of InnerStep (reused across calls).
struct InnerWorkspace {
  std::vector<float> d_out, grad;
  std::vector<double> log_prob;
};

// The inner step of one task at parameters θ (and context `context` for CAVIA; first order):
// forward on the packed pre-update rows into `act` (deltas kept when `keep_deltas`, for the
// second-order terms), and the adapted context (CAVIA, context − lr·∇_φ L_in) or parameters
// (MAML, θ − lr·∇_θ L_in) into `adapted`. Returns L_in.
double InnerStep(MlpEngine& engine, const PolicyHead& head, const float* theta,
                 const float* context, const PackedRows& rows, MetaAlgorithm algorithm, double lr,
                 MlpActivations& act, std::vector<float>& adapted, InnerWorkspace& workspace,
                 bool keep_deltas = true);

class MetaObjective : public rl::TrpoObjective {
 public:
  // `tasks` (with pre_act/adapted from InnerStep at θ_old = `theta`, post rows packed) must
  // outlive the objective; θ_old is copied (the line search overwrites the caller's vector).
  MetaObjective(MlpEngine& engine, const PolicyHead& head, std::span<const float> theta,
                std::vector<TaskPass>& tasks, const MetaObjectiveOptions& options);
  // A new step from θ_old = theta (the tasks re-prepared); scratch buffers are kept.
  void Reset(std::span<const float> theta);

  int64_t num_parameters() const override { return static_cast<int64_t>(theta_.size()); }
  double LossAndGradient(std::span<float> gradient) override;
  void KlHessianVectorProduct(std::span<const float> v, std::span<float> out) override;
  rl::TrpoEvaluation Evaluate(std::span<const float> theta) override;

  int hessian_products() const { return hessian_products_; }
  bool explicit_jacobians() const { return explicit_; }
  bool shared_pre_rows() const { return shared_; }
  int64_t shared_rows() const { return union_rows_; }
  // Rows the Fisher products used at the last step, summed over tasks (after PrepareKlRows).
  int64_t kl_product_rows() const;

 private:
  // Scratch and accumulator of one lane of tasks.
  struct Lane {
    explicit Lane(const MlpLayout& layout) : engine(layout) {}
    MlpEngine engine;
    MlpTangents tan;
    MlpActivations pre_scratch, post_scratch;
    InnerWorkspace inner;
    std::vector<float> acc, d_out, dd_out, u, dphi, pvec, pvec2, adapted, fd_adapted, direction;
    std::vector<double> log_prob;
    double loss = 0.0, kl = 0.0;
  };

  // A task's post-update rows merged by observation for the Fisher products (κ summed, no
  // actions), with their activations at the adapted point of θ_old; `merged` false: the task's
  // own post rows and post_act are used.
  struct KlRows {
    bool ready = false, merged = false;
    PackedRows rows;
    MlpActivations act;
  };

  bool cavia() const { return options_.algorithm == MetaAlgorithm::kCavia; }
  // Task i's rows and θ_old activations for the Fisher products (merged on first use per step).
  std::pair<const PackedRows*, MlpActivations*> KlProductRows(Lane& lane, size_t i);
  // The adapted point of task i at θ_old.
  const float* PostTheta(size_t i) const;
  const float* PostContext(size_t i) const;
  // Runs fn(lane, task, acc) for every task, lanes side by side, tasks of a lane in order; acc is
  // `out` for lane 0 and the lane's zeroed buffer for the others. Afterwards out += the other
  // lanes' buffers, in lane order (skipped when out is null), and the lanes' loss/kl are summed
  // in lane order into the returned pair.
  template <typename Fn>
  std::pair<double, double> ForEachTask(float* out, Fn&& fn);
  // out += (∂(adapted)/∂θ)ᵀ w given the adapted-space gradient w: CAVIA w = u (context),
  // MAML w [P]. Uses the task's Jacobian when given, else the pre-update activations `act`.
  void AddInnerTranspose(Lane& lane, const float* jacobian, const float* theta,
                         const MlpActivations& act, const PackedRows& rows, const float* w,
                         float* out);
  const float* Jacobian(size_t task) const;  // null unless explicit
  // ∇_θ KL(θ ‖ θ_old) through the inner step (finite-difference products).
  void KlGradient(const float* theta, float* out);
  void ExactProduct(std::span<const float> v, std::span<float> out);
  // CAVIA, kExplicit: ∂φ'_i/∂θ of every task, [context_dim × P] each.
  void BuildJacobians();
  // kShared: merges the tasks' pre-update rows (false if their contexts differ) and, once per
  // step, the merged rows' activations at θ_old with unit coefficients.
  bool MergePreRows();
  void PrepareShared();
  // kShared: every task's adapted context at θ from one pass over the merged rows (their inner
  // gradients Σ_r c_i[r] ∇_φ log π_r, from per-row context gradients) into shared_adapted_.
  void SharedInnerSteps(const float* theta);
  // kShared: out += Σ_i (∂φ'_i/∂θ)ᵀ u_i for the tasks' u_i in task_u_.
  void AddSharedInnerTranspose(float* out);
  // Under MPI: every rank's tasks' u_i to every rank (before AddSharedInnerTranspose).
  void GatherTaskU();

  MlpEngine& engine_;
  const PolicyHead& head_;
  std::vector<float> theta_;  // θ_old
  std::vector<TaskPass>& tasks_;
  MetaObjectiveOptions options_;
  int64_t context_dim_;
  int hessian_products_ = 0;
  bool explicit_ = false;
  std::vector<std::vector<float>> jacobians_;  // storage reused across steps
  bool jacobians_ready_ = false;
  // kShared: the merged rows, each task's coefficients on them [tasks × rows], scratch.
  bool shared_ = false, shared_ready_ = false;
  int64_t union_rows_ = 0;
  PackedRows union_;
  std::vector<float> task_coef_, task_u_, task_dphi_, union_d_out_, union_dd_out_, union_rows_ctx_;
  MlpActivations union_act_;
  MlpTangents union_tan_;
  // kShared, the line search's evaluations: the merged rows at a trial θ (not θ_old).
  MlpActivations trial_act_;
  std::vector<float> trial_d_out_, trial_grad_rows_, shared_adapted_;
  std::vector<KlRows> kl_rows_;  // per task
  std::vector<Lane> lanes_;
  std::unique_ptr<ThreadPool> pool_;  // when options.threads > 1
  std::vector<float> fd_plus_, fd_minus_, fd_theta_;
};

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_CAVIA_META_OBJECTIVE_H_
