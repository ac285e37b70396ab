// PEARL's networks as hand-differentiated multilayer perceptrons over BLAS (thesis §4.5.2,
// Table 4.3; issue 22 §3): rlkit's FlattenMlp — ReLU hidden layers and one linear output — for
// the context encoder, Q1, Q2, V and the target V̄, and the actor's trunk with its two linear
// heads (mean, log σ), whose hidden layers are ReLU or, for the neuromodulated actor, NMLinear with
// the soft gate (nn/nm_linear.h):
//   plain  y = ReLU(W x + b)
//   NM     a = W_s x + b_s, h = ReLU(W_g x + b_g), s = tanh(W_m h + b_m), y = ReLU(a ⊙ s)
//   heads  o_k = W_k y_L + b_k
// Parameters are one flat float vector in LibTorch's `parameters()` order of the same module
// (rl/sac/rlkit_mlp.h, rl/sac/tanh_gaussian_policy.h: per layer weight [out, in] row-major, then
// bias; NM layers std, in_nm, out_nm), so weights copy between the two paths unchanged. ReLU'(0)
// = 0 as in PyTorch (the derivative is taken where the output is positive).
//
// Torch-free. Activations and scratch live in `DenseNetPass`, which grows to the largest batch
// seen and is then reused; a network object holds only its shape.
#ifndef NEUROMOD_SYSTEMS_METARL_PEARL_FAST_DENSE_NET_H_
#define NEUROMOD_SYSTEMS_METARL_PEARL_FAST_DENSE_NET_H_

#include <cstdint>
#include <vector>

namespace neuromod::metarl::fast {

struct DenseNetSpec {
  int64_t input = 0;
  std::vector<int64_t> hidden;
  int64_t nm_size = 0;         // > 0: the hidden layers are soft-gated NMLinear layers
  std::vector<int64_t> heads;  // output widths of the linear heads on the last hidden layer
};

// What one forward keeps for its backward.
struct DenseNetPass {
  struct Layer {
    std::vector<float> y;        // output [rows, out]
    std::vector<float> a, h, s;  // NM: W_s x + b_s, modulators, gate
  };
  int64_t rows = 0;
  const float* input = nullptr;  // not owned
  std::vector<Layer> layers;
  std::vector<std::vector<float>> heads;  // [rows, width_k]
  // Backward scratch.
  std::vector<float> dy, dy_next, dq, du, dh;
};

class DenseNet {
 public:
  explicit DenseNet(DenseNetSpec spec);
  const DenseNetSpec& spec() const { return spec_; }
  int64_t num_parameters() const { return size_; }

  // Rows [rows, input] (must outlive `pass` while it is used).
  void Forward(const float* theta, const float* input, int64_t rows, DenseNetPass& pass) const;
  // d_heads[k] = ∂L/∂o_k [rows, width_k] (null: zero). Adds ∂L/∂θ into `grad` (skipped when null)
  // and writes ∂L/∂input [rows, input] into `d_input` (when not null).
  void Backward(const float* theta, DenseNetPass& pass, const std::vector<const float*>& d_heads,
                float* grad, float* d_input) const;

 private:
  struct LayerOffsets {
    int64_t in = 0, out = 0;
    int64_t w = 0, b = 0;                    // plain, or NM's W_s, b_s
    int64_t wg = 0, bg = 0, wm = 0, bm = 0;  // NM
  };
  DenseNetSpec spec_;
  std::vector<LayerOffsets> layers_;
  std::vector<LayerOffsets> heads_;
  int64_t size_ = 0;
};

}  // namespace neuromod::metarl::fast

#endif  // NEUROMOD_SYSTEMS_METARL_PEARL_FAST_DENSE_NET_H_
