// PEARL's probabilistic task inference (thesis §4.3.3, Eq. 4.6: q_φ(z|c) and its KL to the unit
// prior; Algorithm 2 lines 6, 14, 17). After katerakelly/oyster 44e20fd, `rlkit/torch/sac/
// agent.py`:
//   - the context encoder maps each transition (s, a, r) of a task's context to a Gaussian
//     factor Ψ(z|c_n) = N(μ_n, σ²_n), μ = first `latent` outputs, σ² = softplus(the rest);
//   - the posterior is their product (permutation-invariant):
//       σ² = 1 / Σ_n 1/max(σ²_n, 1e-7),   μ = σ² Σ_n μ_n / max(σ²_n, 1e-7);
//   - the information bottleneck: KL(N(μ, σ²) || N(0, I)) summed over latent dimensions and
//     tasks, = Σ ½(σ² + μ² − 1 − log σ²);
//   - z = μ + σ ε (reparameterised); the prior is N(0, I).
#ifndef NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_POSTERIOR_H_
#define NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_POSTERIOR_H_

#include <ATen/core/Generator.h>
#include <torch/types.h>

namespace neuromod::metarl {

inline constexpr double kPearlMinVariance = 1e-7;

struct GaussianPosterior {
  torch::Tensor mean;      // [tasks, latent]
  torch::Tensor variance;  // [tasks, latent]
};

// Product of the per-transition factors: means and variances [tasks, transitions, latent].
GaussianPosterior ProductOfGaussians(const torch::Tensor& means, const torch::Tensor& variances);
// Splits encoder outputs [tasks, transitions, 2·latent] into factors and multiplies them.
GaussianPosterior PosteriorFromEncoderOutput(const torch::Tensor& params, int64_t latent);
// The prior N(0, I) for `tasks` tasks (float32 on the CPU unless `options` say otherwise).
GaussianPosterior UnitPrior(int64_t tasks, int64_t latent, torch::TensorOptions options = {});
// Σ over tasks and dimensions of KL(N(mean, variance) || N(0, I)).
torch::Tensor KlToUnitPrior(const GaussianPosterior& posterior);
// z = mean + sqrt(variance) ε, ε ~ N(0, I) from `generator` (a CPU generator: ε is drawn on
// the CPU and moved to the posterior's device); [tasks, latent].
torch::Tensor SampleLatent(const GaussianPosterior& posterior, at::Generator& generator);
// z = mean + sqrt(variance) ε for a given ε [tasks, latent] (the golden test's fixed draws).
torch::Tensor LatentFromNoise(const GaussianPosterior& posterior, const torch::Tensor& eps);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_PEARL_PEARL_POSTERIOR_H_
