#include "neuromod/rl/gaussian/diagonal_gaussian.h"

#include <cmath>
#include <numbers>

#include "neuromod/nn/libtorch.h"

namespace neuromod::rl {

namespace {
const double kHalfLog2Pi = 0.5 * std::log(2.0 * std::numbers::pi);
}  // namespace

torch::Tensor GaussianLogProb(const torch::Tensor& mean, const torch::Tensor& log_std,
                              const torch::Tensor& actions) {
  const torch::Tensor z = (actions - mean) * torch::exp(-log_std);
  return (-0.5 * z.pow(2) - log_std - kHalfLog2Pi).sum(-1);
}

torch::Tensor GaussianEntropy(const torch::Tensor& log_std) {
  return (log_std + (0.5 + kHalfLog2Pi)).sum(-1);
}

torch::Tensor SampleGaussian(const torch::Tensor& mean, const torch::Tensor& log_std,
                             at::Generator& generator) {
  torch::NoGradGuard no_grad;
  const torch::Tensor eps = torch::empty(mean.sizes()).normal_(0.0, 1.0, generator);
  return mean + torch::exp(log_std) * eps;
}

}  // namespace neuromod::rl
