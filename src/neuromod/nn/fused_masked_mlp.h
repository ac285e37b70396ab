// Hand-differentiated forward and backward of a ReLU MLP of masked linear layers with linear heads
// on its last hidden layer — the masked actor-critic of thesis §5.4 / Table 5.16 — for the tiny
// minibatches (8 samples) of the reference PPO, where LibTorch's per-op overhead, not arithmetic,
// dominated (~200 ops per minibatch).
//
// Forward, per layer: S_eff = c_t·S_t + Σ_{j<t} c_j·P_j (one GEMV over the stacked previous
// scores P, only for LC/BLC on a new task; otherwise S_t), W_eff = W ⊙ g(S_eff), y = x·W_effᵀ
// (GEMM), ReLU on the trunk. W_eff is recomputed only when the scores, β or the task change.
// Backward: G = ∂L/∂W_eff (GEMM), straight-through d = G ⊙ W, ∂L/∂S_t += c_t·d (c_t = 1 without a
// combination), and for LC/BLC g_j = <d, P_j> (GEMV), g_t = <d, S_t>,
// ∂L/∂β[t, j] += c_j (g_j − Σ_k c_k g_k) — the same maths as the autograd path of MaskedLayer
// (tested against it). Gradients are added to the parameters' `.grad()` buffers, which must exist
// (FlatRmsprop binds them). Buffers grow to the largest batch seen and are then reused.
#ifndef NEUROMOD_NN_FUSED_MASKED_MLP_H_
#define NEUROMOD_NN_FUSED_MASKED_MLP_H_

#include <cstdint>
#include <span>
#include <vector>

namespace neuromod::nn {

class MaskedLayer;

class FusedMaskedMlp {
 public:
  // `trunk` layers (ReLU after each) feed every one of `heads`; all are linear masked layers with
  // weights [out, in]. The layers must outlive this object.
  FusedMaskedMlp(std::vector<MaskedLayer*> trunk, std::vector<MaskedLayer*> heads);

  // x: [batch, in] row-major; head_outputs[h]: [batch, out_h]. Keeps the activations for
  // Backward.
  void Forward(const float* x, int64_t batch, std::span<float* const> head_outputs);
  // Adds the gradient of the last Forward's loss, given ∂L/∂(head h output) [batch, out_h], to
  // the current task's scores (and β for LC/BLC).
  void Backward(std::span<const float* const> head_output_grads);

 private:
  struct Layer {
    MaskedLayer* layer = nullptr;
    int64_t out = 0, in = 0;
    std::vector<float> effective_weight;  // W ⊙ g(S_eff), [out, in]
    std::vector<float> scratch;           // S_eff, then ∂L/∂W_eff
    std::vector<float> coefficients;      // softmax(β[t, 0..t]) when combining
    std::vector<float> dots;              // g_0 .. g_t
    bool combination = false;
    // Cache key of effective_weight.
    int task = -1;
    const void* own_data = nullptr;
    int64_t own_version = -1;
    const void* beta_data = nullptr;
    int64_t beta_version = -1;
    const float* previous = nullptr;  // the layer's stacked previous scores (combining only)
  };

  void Refresh(Layer& l);
  void AccumulateParameterGradients(Layer& l);

  std::vector<Layer> trunk_;
  std::vector<Layer> heads_;
  int64_t batch_ = 0;
  std::vector<float> input_;                     // x of the last Forward
  std::vector<std::vector<float>> activations_;  // per trunk layer, after ReLU
  std::vector<float> grad_hidden_, grad_hidden_next_;
};

}  // namespace neuromod::nn

#endif  // NEUROMOD_NN_FUSED_MASKED_MLP_H_
