#include "neuromod/nn/mask_ops.h"

#include <torch/torch.h>

#include <cmath>

#include "neuromod/core/error.h"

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

torch::Tensor ThresholdMask(const torch::Tensor& scores, MaskType type, bool strict) {
  torch::NoGradGuard no_grad;
  const torch::Tensor keep = strict ? scores.gt(0) : scores.ge(0);
  if (type == MaskType::kBinary) return keep.to(scores.scalar_type());
  return scores * keep;
}

namespace {

// y = W ⊙ g(S); backward: grad_S = grad_y ⊙ W (straight-through over g).
class MaskedWeightFunction : public torch::autograd::Function<MaskedWeightFunction> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& scores,
                               const torch::Tensor& weight, bool continuous, bool strict) {
    ctx->save_for_backward({weight});
    const torch::Tensor keep = strict ? scores.gt(0) : scores.ge(0);
    if (continuous) return torch::where(keep, weight * scores, torch::zeros({}, weight.options()));
    return torch::where(keep, weight, torch::zeros({}, weight.options()));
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
    const torch::Tensor keep = strict ? scores.gt(0) : scores.ge(0);
    if (type == MaskType::kContinuous) return weight * scores * keep;
    return weight * keep;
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
