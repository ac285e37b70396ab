// SAC's squashed-Gaussian actor (thesis §4.3.3, Eq. 4.4; PEARL's policy on [obs, z]). After
// dlpbc/nm-metarl e90252a `nm_oyster/rlkit/torch/sac/policies.py` (TanhGaussianPolicy, as in
// katerakelly/oyster 44e20fd) and rlkit's `TanhNormal`:
//   - an rlkit MLP trunk ([300]×3, ReLU, fanin init, biases 0.1) with two heads, `last_fc`
//     (mean) and `last_fc_log_std`, both U(±1e-3);
//   - log σ clamped to [−20, 2]; u = μ + σ ε, ε ~ N(0, I) (reparameterised); a = tanh(u);
//   - log π(a) = Σ_i [log N(u_i; μ_i, σ_i) − log(1 − a_i² + 1e-6)] (the tanh change of
//     variables with rlkit's ε = 1e-6);
//   - deterministic: a = tanh(μ).
// With `nm_size` > 0 the trunk is PEARL's neuromodulated actor (thesis §4.4.1 applied to SAC,
// §4.5.2; dlpbc/nm-metarl e90252a `nm_oyster/rlkit/torch/sac/policies.py` NMTanhGaussianPolicy on
// `networks.py` NMMlp and `rlkit/torch/nmlinear.py`): every hidden layer is an NM layer
// h ← ReLU((W_s h + b_s) ⊙ tanh(W_m ReLU(W_g h + b_g) + b_m)) with the soft gate (NMMlp builds
// NMLinear with its default gating 'soft'); the three weights get rlkit's fanin_init
// (U(±1/√size(0)): 1/√out for W_s and W_m, 1/√nm for W_g), the three biases 0.1; the heads are
// the plain ones above.
#ifndef NEUROMOD_RL_SAC_TANH_GAUSSIAN_POLICY_H_
#define NEUROMOD_RL_SAC_TANH_GAUSSIAN_POLICY_H_

#include <ATen/core/Generator.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>

#include <vector>

#include "neuromod/nn/nm_linear.h"

namespace neuromod::rl::sac {

inline constexpr double kLogStdMin = -20.0;
inline constexpr double kLogStdMax = 2.0;
inline constexpr double kTanhEpsilon = 1e-6;

struct TanhGaussianOutput {
  torch::Tensor action;    // tanh(u), [B, A]
  torch::Tensor mean;      // μ, [B, A]
  torch::Tensor log_std;   // clamped log σ, [B, A]
  torch::Tensor log_prob;  // [B, 1]; undefined when deterministic
  torch::Tensor pre_tanh;  // u, [B, A]; undefined when deterministic
};

// log π of a = tanh(u) for u drawn from N(mean, exp(log_std)): the Gaussian density of u minus
// the tanh correction, summed over action dimensions, [B, 1].
torch::Tensor TanhGaussianLogProb(const torch::Tensor& pre_tanh, const torch::Tensor& mean,
                                  const torch::Tensor& log_std);

struct TanhGaussianPolicyOptions {
  TanhGaussianPolicyOptions(int64_t input_size, int64_t action_dim)
      : input_size_(input_size), action_dim_(action_dim) {}
  TORCH_ARG(int64_t, input_size);
  TORCH_ARG(int64_t, action_dim);
  TORCH_ARG(std::vector<int64_t>, hidden_sizes) = std::vector<int64_t>{300, 300, 300};
  TORCH_ARG(double, init_w) = 1e-3;
  // Neuromodulators per hidden layer; 0 = the standard MLP trunk.
  TORCH_ARG(int64_t, nm_size) = 0;
};

// One NM hidden layer with NMMlp's initialisation (soft gate; fanin weights; biases `bias_value`).
nn::NMLinear MakeNMHiddenLayer(int64_t in, int64_t out, int64_t nm_size, at::Generator& generator,
                               double bias_value = 0.1);

class TanhGaussianPolicyImpl : public torch::nn::Module {
 public:
  TanhGaussianPolicyImpl(const TanhGaussianPolicyOptions& options, at::Generator generator);
  // Stochastic (reparameterised, with log π) unless `deterministic`; ε comes from `generator`.
  TanhGaussianOutput forward(const torch::Tensor& input, at::Generator& generator,
                             bool deterministic = false);
  // Stochastic with a given ε [B, A] (u = μ + σ ε): the golden test's fixed draws.
  TanhGaussianOutput ForwardWithNoise(const torch::Tensor& input, const torch::Tensor& eps);
  // The trunk's last hidden activations.
  torch::Tensor Trunk(const torch::Tensor& input);
  const TanhGaussianPolicyOptions& options() const { return options_; }
  bool neuromodulated() const { return options_.nm_size() > 0; }
  const std::vector<nn::NMLinear>& nm_hidden() const { return nm_hidden_; }

 private:
  TanhGaussianPolicyOptions options_;
  std::vector<torch::nn::Linear> hidden_;  // standard trunk
  std::vector<nn::NMLinear> nm_hidden_;    // neuromodulated trunk (nm_size > 0)
  torch::nn::Linear mean_{nullptr};
  torch::nn::Linear log_std_{nullptr};
};
TORCH_MODULE(TanhGaussianPolicy);

}  // namespace neuromod::rl::sac

#endif  // NEUROMOD_RL_SAC_TANH_GAUSSIAN_POLICY_H_
