// One task of a meta-batch on its way through CAVIA's / MAML's inner loop (thesis §4.3.2,
// Algorithm 1; cavia's `MetaLearner.adapt`, `inner_loss`, `surrogate_loss`):
//
//  1. the pre-update ("train") trajectories: the linear feature baseline is fitted on them, GAE
//     (γ 0.95, τ 1.0) over the masked baseline values, then `weighted_normalize`;
//  2. the inner loss L_in = −mean_b [Σ_t m·log π·Â / Σ_t m], one gradient step on the context
//     (CAVIA) or on every parameter (MAML);
//  3. the post-update ("valid") trajectories' advantages use the same baseline — fitted on the
//     pre-update trajectories and never refitted (a reference quirk, kept).
//
// For the engine the valid steps are packed into rows (time-major order) with the per-row
// coefficients that fold the reference's reductions in: a row (t, b) of task i gets
//   inner:     c = −Â_{t,b} / (len_b · B)                           (L_in = Σ c·log π)
//   surrogate: c = −Â'_{t,b} / (len_b · B · N)                      (L = Σ c·exp(log π − log
//   π_old)) KL:        κ = 1 / (len_b · B · N [· A for Gaussian heads])     (KL = Σ κ·Σ_d KL_d)
// i.e. per-trajectory time averages, then means over trajectories, tasks and (Gaussian) action
// dimensions — the reference's `weighted_mean(..., dim=0)` followed by `torch.mean`.
#ifndef NEUROMOD_SYSTEMS_METARL_CAVIA_TASK_PASS_H_
#define NEUROMOD_SYSTEMS_METARL_CAVIA_TASK_PASS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "neuromod/rl/linear_feature_baseline.h"
#include "neuromod/systems/metarl/cavia/sampler.h"
#include "neuromod/systems/metarl/engine/mlp_engine.h"

namespace neuromod::metarl {

// A task's valid steps as engine rows. With aggregation (RowDedup) a row stands for every step
// with the same observation and action (byte-equal): its coefficients are the sums of theirs, so
// every quantity of the inner and outer loops — Σ c·log π, Σ c·exp(log π − log π_old), Σ κ·KL
// and all their derivatives, each linear in the rows' coefficients — is unchanged up to the
// order of summation, while the network sees each distinct (input, action) once.
struct PackedRows {
  int64_t rows = 0;
  int64_t steps = 0;           // valid steps the rows stand for (== rows unless aggregated)
  std::vector<float> obs;      // [rows, obs_dim]
  std::vector<float> actions;  // [rows, action_values]
  std::vector<float> coef;     // loss coefficients
  std::vector<float> kappa;    // KL weights (post-update rows)
  std::vector<double> old_log_prob;
};

// Writes the normalised advantages [T, B] of `rollouts` under `baseline` (GAE with the masked
// baseline values, then masked weighted normalisation).
void Advantages(const TaskRollouts& rollouts, const rl::LinearFeatureBaseline& baseline,
                double gamma, double tau, std::vector<float>& advantages);
// Fits `baseline` to the discounted returns of `rollouts`.
void FitBaseline(const TaskRollouts& rollouts, double gamma, rl::LinearFeatureBaseline& baseline);
// Whether PackRows aggregates steps with byte-equal (observation, action): `kAuto` does when
// that removes at least a tenth of the rows (CT-graph's finite observation set: yes; continuous
// observations or actions: no duplicates, the dense rows), `kOn` whenever any row repeats, `kOff`
// never (the per-step rows in time-major order).
enum class RowDedup { kAuto, kOn, kOff };
RowDedup ParseRowDedup(const std::string& name);  // "auto" | "on" | "off"
std::string RowDedupName(RowDedup mode);

// Packs the valid steps with c = coef_scale·Â/len_b and κ = kappa_scale/len_b; aggregated rows
// (first-occurrence order) carry the double-precision sums of their steps' c and κ.
void PackRows(const TaskRollouts& rollouts, const std::vector<float>& advantages, double coef_scale,
              double kappa_scale, PackedRows& out, RowDedup dedup = RowDedup::kOff);

struct TaskPass {
  TaskRollouts pre, post;
  std::vector<float> pre_advantages, post_advantages;  // [T, B], normalised
  std::optional<rl::LinearFeatureBaseline> baseline;
  PackedRows pre_rows, post_rows;
  MlpActivations pre_act;      // at θ_old with the inner loss's deltas
  MlpActivations post_act;     // at the adapted point (after the meta-gradient)
  std::vector<float> context;  // CAVIA: the context the pre-update pass used (zeros)
  std::vector<float> adapted;  // CAVIA: φ' [context_dim]; MAML: θ' [P]
  double inner_loss = 0.0;
};

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_CAVIA_TASK_PASS_H_
