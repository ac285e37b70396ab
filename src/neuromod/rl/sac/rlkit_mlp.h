// rlkit's MLP and initialisation, used by SAC's critics and PEARL's context encoder (thesis
// §4.5.2, Table 4.3: [300]×3 Q/V networks, [200]×3 inference network). After
// katerakelly/oyster 44e20fd, `rlkit/torch/networks.py` (Mlp, FlattenMlp) and
// `rlkit/torch/pytorch_util.py` (fanin_init):
//   - hidden layers: Linear + ReLU; weights U(±1/√w.size(0)) — `fanin_init` takes size(0) of
//     PyTorch's [out, in] weight, i.e. 1/√out_features, an rlkit quirk (not 1/√in) — biases 0.1;
//   - last layer: weight and bias U(±init_w), init_w = 3e-3 for Mlp (critics, encoder) and 1e-3
//     for the policy heads;
//   - identity output. Every draw comes from the explicit generator, layer by layer, weight then
//     bias.
#ifndef NEUROMOD_RL_SAC_RLKIT_MLP_H_
#define NEUROMOD_RL_SAC_RLKIT_MLP_H_

#include <ATen/core/Generator.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>

#include <vector>

namespace neuromod::rl::sac {

// rlkit's fanin_init: weight ~ U(±1/√weight.size(0)).
void FaninInit(torch::Tensor& weight, at::Generator& generator);
// U(±bound) in place.
void UniformInit(torch::Tensor& tensor, double bound, at::Generator& generator);
// A hidden Linear with rlkit's hidden init (fanin weight, bias 0.1).
torch::nn::Linear MakeHiddenLinear(int64_t in, int64_t out, at::Generator& generator,
                                   double bias_value = 0.1);
// An output Linear with weight and bias U(±init_w).
torch::nn::Linear MakeLastLinear(int64_t in, int64_t out, double init_w, at::Generator& generator);

struct RlkitMlpOptions {
  RlkitMlpOptions(int64_t input_size, int64_t output_size)
      : input_size_(input_size), output_size_(output_size) {}
  TORCH_ARG(int64_t, input_size);
  TORCH_ARG(int64_t, output_size);
  TORCH_ARG(std::vector<int64_t>, hidden_sizes) = std::vector<int64_t>{300, 300, 300};
  TORCH_ARG(double, init_w) = 3e-3;
  TORCH_ARG(double, bias_value) = 0.1;
};

class RlkitMlpImpl : public torch::nn::Module {
 public:
  RlkitMlpImpl(const RlkitMlpOptions& options, at::Generator generator);
  torch::Tensor forward(const torch::Tensor& input);
  const RlkitMlpOptions& options() const { return options_; }
  const std::vector<torch::nn::Linear>& hidden() const { return hidden_; }
  const torch::nn::Linear& last() const { return last_; }

 private:
  RlkitMlpOptions options_;
  std::vector<torch::nn::Linear> hidden_;
  torch::nn::Linear last_{nullptr};
};
TORCH_MODULE(RlkitMlp);

// Polyak averaging: target ← (1 − τ) target + τ source, parameter by parameter (rlkit's
// soft_update_from_to). Both modules must have the same parameter list.
void SoftUpdate(torch::nn::Module& source, torch::nn::Module& target, double tau);
// target ← source (rlkit's copy_model_params_from_to; the target V starts as a copy).
void HardUpdate(torch::nn::Module& source, torch::nn::Module& target);

}  // namespace neuromod::rl::sac

#endif  // NEUROMOD_RL_SAC_RLKIT_MLP_H_
