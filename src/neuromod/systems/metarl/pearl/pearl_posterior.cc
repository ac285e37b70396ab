#include "neuromod/systems/metarl/pearl/pearl_posterior.h"

#include "neuromod/nn/libtorch.h"

namespace neuromod::metarl {

GaussianPosterior ProductOfGaussians(const torch::Tensor& means, const torch::Tensor& variances) {
  const torch::Tensor clamped = torch::clamp(variances, kPearlMinVariance);
  GaussianPosterior p;
  p.variance = 1.0 / torch::sum(torch::reciprocal(clamped), 1);
  p.mean = p.variance * torch::sum(means / clamped, 1);
  return p;
}

GaussianPosterior PosteriorFromEncoderOutput(const torch::Tensor& params, int64_t latent) {
  const torch::Tensor mu = params.narrow(2, 0, latent);
  const torch::Tensor variance = torch::softplus(params.narrow(2, latent, latent));
  return ProductOfGaussians(mu, variance);
}

GaussianPosterior UnitPrior(int64_t tasks, int64_t latent, torch::TensorOptions options) {
  return {torch::zeros({tasks, latent}, options), torch::ones({tasks, latent}, options)};
}

torch::Tensor KlToUnitPrior(const GaussianPosterior& p) {
  // torch.distributions.kl_divergence(Normal(μ, σ), Normal(0, 1)) per element:
  // ½ (σ² + μ² − 1) − log σ.
  const torch::Tensor kl = 0.5 * (p.variance + p.mean.pow(2) - 1.0) - 0.5 * torch::log(p.variance);
  return kl.sum();
}

torch::Tensor SampleLatent(const GaussianPosterior& p, at::Generator& generator) {
  const torch::Tensor eps =
      at::normal(0.0, 1.0, p.mean.sizes(), generator, p.mean.options().device(torch::kCPU));
  return LatentFromNoise(p, eps.to(p.mean.device()));
}

torch::Tensor LatentFromNoise(const GaussianPosterior& p, const torch::Tensor& eps) {
  return p.mean + torch::sqrt(p.variance) * eps;
}

}  // namespace neuromod::metarl
