// The neuromodulated fully connected layer of thesis Ch. 4 (§4.4.1, Eqs. 4.7–4.11, Fig. 4.1b;
// §4.9.1), as the authors' code computes it (dlpbc/nm-metarl e90252a,
// `nm_cavia/rl/policies/nmlinear.py` and the functional forwards of `normal_mlp.py` /
// `categorical_mlp.py`):
//
//   a   = W_s x + b_s               standard neurons' pre-activation   (thesis h^s)
//   h_m = ReLU(W_g x + b_g)         neuromodulators                     (thesis g)
//   g   = tanh(W_m h_m + b_m)       gate projected onto the standard neurons (thesis h^m);
//                                   hard gate: sign(g) with sign(0) = 1
//   y   = ReLU(a ⊙ g)               layer output (the gate multiplies the pre-activation)
//
// Three Linear sub-modules named as the reference's (`std`, `in_nm`, `out_nm`), each with a bias;
// weights Xavier-uniform and biases zero, drawn from the caller's generator in the order std,
// in_nm, out_nm (the reference's `weight_init`). Gate semantics and the hard gate's zero gradient
// are described in nn/nm_gate.h. `NMLinearForward` is the functional form over explicit tensors
// (what CAVIA's and MAML's adapted parameters need); `ForwardActivities` exposes (a, h_m, g, y)
// for the representation analysis (thesis §4.6.2).
#ifndef NEUROMOD_NN_NM_LINEAR_H_
#define NEUROMOD_NN_NM_LINEAR_H_

#include <ATen/core/Generator.h>
#include <torch/arg.h>
#include <torch/nn/cloneable.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include <cstdint>

#include "neuromod/nn/nm_gate.h"

namespace neuromod::nn {

struct NMLinearOptions {
  NMLinearOptions(int64_t in_features, int64_t out_features, int64_t nm_features)
      : in_features_(in_features), out_features_(out_features), nm_features_(nm_features) {}
  TORCH_ARG(int64_t, in_features);
  TORCH_ARG(int64_t, out_features);
  TORCH_ARG(int64_t, nm_features);
  TORCH_ARG(NMGate, gate) = NMGate::kHard;  // the reference's default (`--nm-gate hard`)
  TORCH_ARG(HardGateGradient, hard_gradient) = HardGateGradient::kZero;
};

// The layer's activities for one input batch, each [batch, features].
struct NMLinearActivities {
  torch::Tensor a;    // W_s x + b_s
  torch::Tensor h_m;  // ReLU(W_g x + b_g)
  torch::Tensor g;    // the gate as applied: tanh(...) (soft) or ±1 (hard)
  torch::Tensor y;    // ReLU(a ⊙ g)
};

// The six parameter tensors of one layer (explicit, e.g. adapted copies).
struct NMLinearParameters {
  torch::Tensor std_weight, std_bias;        // [out, in], [out]
  torch::Tensor in_nm_weight, in_nm_bias;    // [nm, in], [nm]
  torch::Tensor out_nm_weight, out_nm_bias;  // [out, nm], [out]
};

// The layer's computation on explicit parameters, differentiable as the reference's.
NMLinearActivities NMLinearForward(const torch::Tensor& x, const NMLinearParameters& p, NMGate gate,
                                   HardGateGradient hard_gradient);

// PyTorch's nn.init.xavier_uniform_ (gain 1): U(±sqrt(6 / (fan_in + fan_out))), from `generator`.
void XavierUniformInit(torch::Tensor& weight, at::Generator generator);

class NMLinearImpl : public torch::nn::Cloneable<NMLinearImpl> {
 public:
  NMLinearImpl(const NMLinearOptions& options, at::Generator generator);
  // Cloneable: re-creates the sub-modules (zero-initialised; load or copy parameters after).
  void reset() override;
  // Xavier-uniform weights, zero biases, drawn in the order std, in_nm, out_nm.
  void ResetParameters(at::Generator generator);

  torch::Tensor forward(const torch::Tensor& x) { return ForwardActivities(x).y; }
  NMLinearActivities ForwardActivities(const torch::Tensor& x);
  NMLinearParameters parameters_struct() const;

  const NMLinearOptions& options() const { return options_; }
  torch::nn::Linear std_layer{nullptr}, in_nm{nullptr}, out_nm{nullptr};

 private:
  NMLinearOptions options_;
};
TORCH_MODULE(NMLinear);

}  // namespace neuromod::nn

#endif  // NEUROMOD_NN_NM_LINEAR_H_
