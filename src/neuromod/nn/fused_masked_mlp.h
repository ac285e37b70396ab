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
// (FlatRmsprop binds them). The layers are FusedLayers of the generic driver (nn/fused_mlp.h),
// which does the GEMMs and ReLUs.
#ifndef NEUROMOD_NN_FUSED_MASKED_MLP_H_
#define NEUROMOD_NN_FUSED_MASKED_MLP_H_

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "neuromod/nn/fused_mlp.h"

namespace neuromod::nn {

class MaskedLayer;

class FusedMaskedMlp {
 public:
  // `trunk` layers (ReLU after each) feed every one of `heads`; all are linear masked layers with
  // weights [out, in]. The layers must outlive this object.
  FusedMaskedMlp(std::vector<MaskedLayer*> trunk, std::vector<MaskedLayer*> heads);
  ~FusedMaskedMlp();

  // x: [batch, in] row-major; head_outputs[h]: [batch, out_h]. Keeps the activations for
  // Backward.
  void Forward(const float* x, int64_t batch, std::span<float* const> head_outputs);
  // Adds the gradient of the last Forward's loss, given ∂L/∂(head h output) [batch, out_h], to
  // the current task's scores (and β for LC/BLC).
  void Backward(std::span<const float* const> head_output_grads);
  // Splits the passes over `team` (nn/fused_mlp.h's SetTeam).
  void SetTeam(SpinTeam* team) { mlp_->SetTeam(team); }

 private:
  class Layer;  // a FusedLayer over one MaskedLayer (fused_masked_mlp.cc)
  std::vector<std::unique_ptr<Layer>> layers_;
  std::unique_ptr<FusedMlp> mlp_;
};

}  // namespace neuromod::nn

#endif  // NEUROMOD_NN_FUSED_MASKED_MLP_H_
