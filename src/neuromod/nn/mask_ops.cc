#include "neuromod/nn/mask_ops.h"

#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::nn {

MaskCombination ParseMaskCombination(const std::string& name) {
  if (name == "ri") return MaskCombination::kRandom;
  if (name == "lc") return MaskCombination::kLinear;
  if (name == "blc") return MaskCombination::kBalancedLinear;
  throw ConfigError("unknown mask combination '" + name + "'; expected one of: ri, lc, blc");
}

MaskType ParseMaskType(const std::string& name) {
  if (name == "binary") return MaskType::kBinary;
  if (name == "continuous") return MaskType::kContinuous;
  throw ConfigError("unknown mask type '" + name + "'; expected one of: binary, continuous");
}

std::string MaskCombinationName(MaskCombination c) {
  switch (c) {
    case MaskCombination::kRandom:
      return "ri";
    case MaskCombination::kLinear:
      return "lc";
    case MaskCombination::kBalancedLinear:
      return "blc";
  }
  return "?";
}

namespace {
// 1[S >= 0] (or 1[S > 0]) as float with vectorised float ops only: comparisons into bool tensors
// are ~8x slower in LibTorch 1.13 on CPU and dominated the masked update. floor(clamp(S, −1, 0)) is
// −1 for S < 0 and 0 (or −0) for S >= 0, so adding 1 gives 1[S >= 0] exactly, ties → 1 as in the
// reference; ceil(clamp(S, 0, 1)) is 1[S > 0]. (A NaN score gives NaN rather than 0.)
torch::Tensor BinaryMask(const torch::Tensor& scores, bool strict) {
  if (strict) return torch::clamp(scores, 0.0, 1.0).ceil_();
  return torch::clamp(scores, -1.0, 0.0).floor_().add_(1.0);
}
// g(S): binary mask, or S·1[S >= 0] = max(S, 0) for the continuous mask (the strict variant gives
// the same values: S = 0 contributes 0 either way).
torch::Tensor MaskValues(const torch::Tensor& scores, MaskType type, bool strict) {
  if (type == MaskType::kBinary) return BinaryMask(scores, strict);
  return torch::clamp_min(scores, 0.0);
}
}  // namespace

torch::Tensor ThresholdMask(const torch::Tensor& scores, MaskType type, bool strict) {
  torch::NoGradGuard no_grad;
  return MaskValues(scores, type, strict);
}

namespace {

// y = W ⊙ g(S); backward: grad_S = grad_y ⊙ W (straight-through over g).
class MaskedWeightFunction : public torch::autograd::Function<MaskedWeightFunction> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& scores,
                               const torch::Tensor& weight, bool continuous, bool strict) {
    ctx->save_for_backward({weight});
    return MaskValues(scores, continuous ? MaskType::kContinuous : MaskType::kBinary, strict)
        .mul_(weight);
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const torch::Tensor weight = ctx->get_saved_variables()[0];
    return {grads[0] * weight, torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

torch::Tensor MaskedWeight(const torch::Tensor& scores, const torch::Tensor& weight, MaskType type,
                           bool strict) {
  NEUROMOD_CHECK(scores.sizes() == weight.sizes(), "scores and weight shapes differ");
  if (!torch::GradMode::is_enabled() || !scores.requires_grad()) {
    torch::NoGradGuard no_grad;
    return MaskValues(scores, type, strict).mul_(weight);
  }
  return MaskedWeightFunction::apply(scores, weight, type == MaskType::kContinuous, strict);
}

std::vector<double> InitialCoefficients(MaskCombination combination, int task) {
  NEUROMOD_CHECK(task >= 0, "negative task index");
  if (combination == MaskCombination::kRandom) return {};
  if (task == 0) return {0.0};
  std::vector<double> beta(static_cast<size_t>(task) + 1);
  if (combination == MaskCombination::kLinear) {
    for (auto& b : beta) b = 1.0 / (task + 1);
  } else {
    for (int j = 0; j < task; ++j) beta[static_cast<size_t>(j)] = std::log(0.5 / task);
    beta[static_cast<size_t>(task)] = std::log(0.5);
  }
  return beta;
}

int64_t MaskStorageBytes(int64_t numel, MaskType type) {
  if (type == MaskType::kBinary) return (numel + 7) / 8;
  return numel * static_cast<int64_t>(sizeof(float));
}

std::vector<uint8_t> PackBits(const torch::Tensor& mask) {
  const torch::Tensor flat = mask.detach().ne(0).to(torch::kUInt8).contiguous().view(-1);
  const int64_t n = flat.numel();
  const uint8_t* bits = flat.data_ptr<uint8_t>();
  std::vector<uint8_t> out(static_cast<size_t>((n + 7) / 8), 0);
  for (int64_t i = 0; i < n; ++i) {
    if (bits[i]) out[static_cast<size_t>(i / 8)] |= static_cast<uint8_t>(1u << (i % 8));
  }
  return out;
}

int64_t HammingDistance(const torch::Tensor& a, const torch::Tensor& b) {
  NEUROMOD_CHECK(a.sizes() == b.sizes(), "Hamming distance of masks with different shapes");
  torch::NoGradGuard no_grad;
  return a.ne(0).ne(b.ne(0)).sum().item<int64_t>();
}

}  // namespace neuromod::nn
