// The action head of the meta-RL policies for the hand-differentiated engine (mlp_engine.h):
// log-probabilities, the gradient of Σ_r c_r log π(a_r | o_r) and its forward-mode tangent, the
// KL against the old policy with its gradient and its Gauss–Newton (Fisher) product, and action
// sampling. The same formulas as rl/distributions.h (which the autograd path uses):
//
//   categorical (o = logits z, p = softmax z):  ∂ log π(a)/∂z = e_a − p;  ∂(·)·∂z = −p ⊙ (∂z −
//   p·∂z) Gaussian (o = μ, λ = max(log σ, log 1e-6) with ∂λ/∂ log σ = 1[log σ ≥ log 1e-6], e = a −
//   μ):
//     ∂ log π/∂μ_d = e_d/σ_d²,  ∂ log π/∂λ_d = e_d²/σ_d² − 1,
//     KL(new ‖ old)_d = λ_o − λ_n + (σ_n² + (μ_n − μ_o)²)/(2σ_o²) − ½, whose Hessian at new = old
//     is diag(1/σ², 2) in (μ, λ) — the Fisher matrix, exact for TRPO's KL Hessian at θ_old because
//     the KL's first derivatives vanish there.
// KL weights κ_r multiply a row's KL summed over action dimensions; the caller folds the
// reference's reductions into them (time average per trajectory, means over trajectories, tasks
// and — for Gaussians — action dimensions). Actions are stored as floats: the index for
// categorical heads, A values for Gaussian ones (sampled unclipped).
#ifndef NEUROMOD_SYSTEMS_METARL_ENGINE_POLICY_HEAD_H_
#define NEUROMOD_SYSTEMS_METARL_ENGINE_POLICY_HEAD_H_

#include <cstdint>

#include "neuromod/core/rng.h"
#include "neuromod/systems/metarl/engine/mlp_layout.h"

namespace neuromod::metarl {

class PolicyHead {
 public:
  explicit PolicyHead(const MlpLayout& layout);

  bool gaussian() const { return gaussian_; }
  int64_t out_dim() const { return out_dim_; }
  // Floats per stored action: 1 (categorical index) or the action dimension.
  int64_t action_values() const { return gaussian_ ? out_dim_ : 1; }

  // log π(a_r | o_r).
  void LogProb(const float* out, const float* actions, int64_t rows, const float* theta,
               double* log_prob) const;
  // L = Σ_r coef_r log π(a_r | o_r): d_out = ∂L/∂o [rows, A]; ∂L/∂log σ added into grad_theta's
  // log-std entries (when not null).
  void LogProbGradient(const float* out, const float* actions, const float* coef, int64_t rows,
                       const float* theta, float* d_out, float* grad_theta) const;
  // The tangent of LogProbGradient along ∂o (`tangent_out`, [rows, A]) and the
  // log-std tangent in d_theta (null: 0): writes dd_out, adds the log-std part into dgrad_theta.
  void LogProbGradientTangent(const float* out, const float* tangent_out, const float* actions,
                              const float* coef, int64_t rows, const float* theta,
                              const float* d_theta, float* dd_out, float* dgrad_theta) const;

  // Σ_r κ_r KL(π(o_new) ‖ π(o_old)) with the new and old parameters' log-std.
  double Kl(const float* out_new, const float* out_old, const float* kappa, int64_t rows,
            const float* theta_new, const float* theta_old) const;
  // Its gradient w.r.t. o_new (written) and the new log-std (added into grad_theta).
  void KlGradient(const float* out_new, const float* out_old, const float* kappa, int64_t rows,
                  const float* theta_new, const float* theta_old, float* d_out,
                  float* grad_theta) const;
  // At new = old: d_out = κ ⊙ F ∂o, and the log-std block 2·Σκ·∂λ added into hv_theta.
  void KlFisherProduct(const float* out, const float* tangent_out, const float* kappa, int64_t rows,
                       const float* theta, const float* d_theta, float* d_out,
                       float* hv_theta) const;

  // One action per row: drawn (categorical inverse-CDF of one uniform; Gaussian μ + σ·N(0, 1)
  // per dimension, unclipped) or greedy (argmax, μ).
  void Sample(const float* out, int64_t rows, const float* theta, Rng& rng, float* actions) const;
  void Greedy(const float* out, int64_t rows, float* actions) const;

 private:
  // Clamped log-std λ and the clamp's derivative mask for dimension d.
  double LogStd(const float* theta, int64_t d) const;
  bool LogStdActive(const float* theta, int64_t d) const;

  bool gaussian_;
  int64_t out_dim_;
  int64_t log_std_offset_;
  double min_log_std_;
};

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_ENGINE_POLICY_HEAD_H_
