// The meta-objective of meta_objective.h computed literally as the reference does, with LibTorch
// autograd on the padded [T, B] batches (cavia 91f093a `rl/metalearner.py`: `inner_loss`,
// `adapt` with create_graph, `surrogate_loss`, `kl_divergence`, and `hessian_vector_product` by
// double backpropagation, re-running every task's inner adaptation for each product). It is the
// oracle the engine is tested against and the `engine: autograd` option of a run (much slower).
// Computed in `dtype` (float32 as the reference, or float64 for tests).
#ifndef NEUROMOD_SYSTEMS_METARL_CAVIA_AUTOGRAD_OBJECTIVE_H_
#define NEUROMOD_SYSTEMS_METARL_CAVIA_AUTOGRAD_OBJECTIVE_H_

#include <torch/types.h>

#include <span>
#include <vector>

#include "neuromod/rl/distributions.h"
#include "neuromod/rl/trpo.h"
#include "neuromod/systems/metarl/cavia/meta_objective.h"
#include "neuromod/systems/metarl/cavia/policy.h"
#include "neuromod/systems/metarl/cavia/task_pass.h"

namespace neuromod::metarl {

class AutogradMetaObjective : public rl::TrpoObjective {
 public:
  // Uses each task's pre/post rollouts and advantages (not the packed rows or the engine state).
  AutogradMetaObjective(MetaPolicy policy, std::span<const float> theta,
                        const std::vector<TaskPass>& tasks, const MetaObjectiveOptions& options,
                        torch::Dtype dtype = torch::kFloat32);

  int64_t num_parameters() const override { return theta_old_.numel(); }
  double LossAndGradient(std::span<float> gradient) override;
  void KlHessianVectorProduct(std::span<const float> v, std::span<float> out) override;
  rl::TrpoEvaluation Evaluate(std::span<const float> theta) override;

  // The inner loss and the adapted point of task i at θ (create_graph: differentiable in θ).
  struct Adapted {
    torch::Tensor theta;    // MAML: θ'; CAVIA: θ
    torch::Tensor context;  // CAVIA: φ'; undefined for MAML
    torch::Tensor inner_loss;
  };
  Adapted Adapt(const torch::Tensor& theta, size_t task);

 private:
  struct Batch {
    torch::Tensor obs, actions, mask, advantages;  // [T, B, ·]
  };
  struct Surrogate {
    torch::Tensor loss, kl;
  };
  Batch MakeBatch(const TaskRollouts& r, const std::vector<float>& advantages) const;
  rl::ActionDistribution Policy(const Batch& b, const torch::Tensor& theta,
                                const torch::Tensor& context);
  torch::Tensor LogProb(const rl::ActionDistribution& d, const Batch& b) const;  // [T, B]
  // `old` empty: the old policies are the current ones (detached) and are recorded.
  Surrogate Evaluate(const torch::Tensor& theta, bool record_old);
  torch::Tensor KlOnly(const torch::Tensor& theta);

  MetaPolicy policy_;
  torch::Tensor theta_old_;
  MetaObjectiveOptions options_;
  torch::Dtype dtype_;
  std::vector<Batch> pre_, post_;
  std::vector<rl::ActionDistribution> old_;
};

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_CAVIA_AUTOGRAD_OBJECTIVE_H_
