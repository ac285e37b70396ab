// Returns and generalised advantage estimates (Schulman et al. 2016), the one implementation the
// policy-gradient learners share: PPO (thesis §5.4; mask-lrl's `PPOContinualLearnerAgent`) and
// CAVIA/MAML (thesis §4.3.2; cavia's `episode.py: gae`). Torch-free, on [T, N] float arrays
// (time-major, N parallel trajectories or workers), computed in float32 in the reference's order.
//
//   R_t = r_t + γ (c_t R_{t+1} + u_t)                  value targets, R_T = V(s_T)
//   δ_t = r_t + γ (c_t V_{t+1} + u_t) − V_t
//   A_t = δ_t + γτ c_t A_{t+1}                         (use_gae; else A_t = R_t − V_t)
//
// c_t ("continues") is 1 while the trajectory goes on after step t and 0 where it ended there.
// u_t is the bootstrap value of a step a time limit cut short: V(final observation) where the
// caller treats truncation as non-terminal, 0 elsewhere (`truncation_values` may be null: then
// u = 0 and truncation counts as termination, the reference behaviour of both PPO and CAVIA).
// CAVIA's padded batches pass c = 1 everywhere with V and r zero on padding, which gives its
// recursion exactly.
#ifndef NEUROMOD_RL_ADVANTAGES_H_
#define NEUROMOD_RL_ADVANTAGES_H_

#include <cstdint>

namespace neuromod::rl {

struct AdvantageInputs {
  int64_t steps = 0;                         // T
  int64_t columns = 0;                       // N
  const float* rewards = nullptr;            // [T, N]
  const float* continues = nullptr;          // [T, N]
  const float* values = nullptr;             // [T + 1, N], V(s_T) in the last row
  const float* truncation_values = nullptr;  // [T, N] or null
};

struct AdvantageOptions {
  double gamma = 0.99;
  double tau = 0.95;  // λ of GAE
  bool use_gae = true;
};

// Writes R and A ([T, N] each).
void ComputeReturnsAndAdvantages(const AdvantageInputs& in, const AdvantageOptions& options,
                                 float* returns, float* advantages);

// CAVIA's `weighted_normalize`: μ = Σ A·m / Σ m; o = A·m − μ; σ = sqrt(Σ o²·m / Σ m);
// out = o / (σ + 1e-8), over n entries with mask m (1 valid, 0 padding).
void MaskedWeightedNormalize(const float* advantages, const float* mask, int64_t n, float* out);

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_ADVANTAGES_H_
