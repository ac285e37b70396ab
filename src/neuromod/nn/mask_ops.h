// Modulating-mask primitives shared by the masked layers (thesis §5.3.2, §5.4.1–5.4.3).
//
// A masked layer keeps a frozen backbone W and, per task, trainable scores S. The forward pass
// uses W ⊙ g(S) with g the binary threshold 1[S ≥ 0] (reference `GetSubnet`; the thesis text's
// Eq. 5.1 writes the strict S > 0, available as an option) or the continuous mask S·1[S ≥ 0]
// (Eq. 5.3, reference `GetSubnetContinuous`). Gradients pass straight through g, so
// ∂L/∂S = (∂L/∂W_eff) ⊙ W. Mask LC / BLC (§5.4.2) combine the raw scores of earlier tasks with the
// new task's scores through per-layer softmax coefficients β before thresholding; this header
// has the coefficient initialisations, mask storage sizes and mask comparisons.
#ifndef NEUROMOD_NN_MASK_OPS_H_
#define NEUROMOD_NN_MASK_OPS_H_

#include <torch/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace neuromod::nn {

enum class MaskType {
  kBinary,      // M = 1[S >= 0]  (CT-graph, Minigrid)
  kContinuous,  // M = S * 1[S >= 0]  (Continual World)
};

enum class MaskCombination {
  kRandom,          // Mask RI: each task trains its own randomly initialised scores
  kLinear,          // Mask LC: β[t, 0..t] = 1/(t+1)
  kBalancedLinear,  // Mask BLC: β[t, t] = ln 0.5, β[t, j<t] = ln(0.5 / t)
};

// "ri" / "lc" / "blc" and "binary" / "continuous" (throw ConfigError otherwise).
MaskCombination ParseMaskCombination(const std::string& name);
MaskType ParseMaskType(const std::string& name);
std::string MaskCombinationName(MaskCombination c);

// The mask g(S) (no gradient). `strict`: S > 0 instead of the reference's S >= 0.
torch::Tensor ThresholdMask(const torch::Tensor& scores, MaskType type, bool strict = false);

// W ⊙ g(S) with the straight-through gradient: ∂L/∂S = (∂L/∂W_eff) ⊙ W; W receives none.
// One autograd node (custom Function).
torch::Tensor MaskedWeight(const torch::Tensor& scores, const torch::Tensor& weight, MaskType type,
                           bool strict = false);

// Raw (pre-softmax) initial coefficients β[t, 0..t] for a new task t (empty for kRandom, and
// {0} — unused — for t = 0).
std::vector<double> InitialCoefficients(MaskCombination combination, int task);

// Bytes needed to store one task's mask of `numel` entries: bit-packed for binary masks
// (ceil(numel / 8)), float32 per entry for continuous masks.
int64_t MaskStorageBytes(int64_t numel, MaskType type);

// Bit-packs a binary mask (any float/bool tensor, nonzero = 1), row-major, LSB first.
std::vector<uint8_t> PackBits(const torch::Tensor& mask);
// Number of positions where two binary masks of the same shape differ.
int64_t HammingDistance(const torch::Tensor& a, const torch::Tensor& b);

}  // namespace neuromod::nn

#endif  // NEUROMOD_NN_MASK_OPS_H_
