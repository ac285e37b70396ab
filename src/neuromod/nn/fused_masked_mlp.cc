#include "neuromod/nn/fused_masked_mlp.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/nn/blas.h"
#include "neuromod/nn/kernels.h"
#include "neuromod/nn/masked_layer.h"
#include "neuromod/nn/small_matmul.h"

namespace neuromod::nn {

namespace {

float* GradPointer(const torch::Tensor& param, const char* what) {
  const torch::Tensor& grad = param.grad();
  NEUROMOD_CHECK(grad.defined() && grad.is_contiguous(), "fused masked MLP: ", what,
                 " has no contiguous gradient buffer (bind the parameters to an optimiser)");
  return grad.data_ptr<float>();
}

nn::kernels::MaskFunction MaskFunctionOf(const MaskedLayerOptions& options) {
  if (options.mask_type() == MaskType::kContinuous) return nn::kernels::MaskFunction::kContinuous;
  return options.strict_threshold() ? nn::kernels::MaskFunction::kBinaryStrict
                                    : nn::kernels::MaskFunction::kBinary;
}

}  // namespace

// W_eff = W ⊙ g(S_eff), cached until the scores, β or the task change; the gradient of W_eff is
// written into `scratch` and flows straight through to S_t (and β).
class FusedMaskedMlp::Layer : public FusedLayer {
 public:
  explicit Layer(MaskedLayer* layer)
      : FusedLayer(layer->weight().size(0), layer->weight().size(1)), layer_(layer) {
    effective_weight_.resize(static_cast<size_t>(out() * in()));
    scratch_.resize(static_cast<size_t>(out() * in()));
  }
  const float* Weight() override {
    Refresh();
    return effective_weight_.data();
  }
  GradientTarget Gradients() override { return {scratch_.data(), /*accumulate=*/false, nullptr}; }
  void GradientsWritten() override { AccumulateParameterGradients(); }
  // Small batches: ∂L/∂W_eff is never stored; one pass forms it, the straight-through score
  // gradient and the combination's dot products (nn/small_matmul.h).
  void AccumulateGradients(const float* dy, const float* x, int64_t batch) override;

 private:
  void Refresh();
  void AccumulateParameterGradients();
  // ∂L/∂β[t, j] += c_j (g_j − Σ_k c_k g_k) from dots_ = g_0 .. g_t.
  void AccumulateBetaGradient();

  MaskedLayer* layer_;
  std::vector<float> effective_weight_;  // W ⊙ g(S_eff), [out, in]
  std::vector<float> scratch_;           // S_eff, then ∂L/∂W_eff
  std::vector<float> coefficients_;      // softmax(β[t, 0..t]) when combining
  std::vector<float> dots_;              // g_0 .. g_t
  std::vector<double> wide_dots_;        // g_0 .. g_t of the single-pass backward
  std::vector<float> lanes_;             // its eight-lane partial sums
  bool combination_ = false;
  // Cache key of effective_weight_.
  int task_ = -1;
  const void* own_data_ = nullptr;
  int64_t own_version_ = -1;
  const void* beta_data_ = nullptr;
  int64_t beta_version_ = -1;
  const float* previous_ = nullptr;  // the layer's stacked previous scores (combining only)
};

FusedMaskedMlp::FusedMaskedMlp(std::vector<MaskedLayer*> trunk, std::vector<MaskedLayer*> heads) {
  NEUROMOD_CHECK(!trunk.empty() && !heads.empty(), "fused masked MLP needs a trunk and heads");
  auto make = [this](MaskedLayer* layer) -> FusedLayer* {
    NEUROMOD_CHECK(layer != nullptr && layer->weight().dim() == 2,
                   "fused masked MLP: layers must be linear");
    layers_.push_back(std::make_unique<Layer>(layer));
    return layers_.back().get();
  };
  std::vector<FusedLayer*> trunk_layers, head_layers;
  for (MaskedLayer* layer : trunk) trunk_layers.push_back(make(layer));
  for (MaskedLayer* layer : heads) head_layers.push_back(make(layer));
  mlp_ = std::make_unique<FusedMlp>(std::move(trunk_layers), std::move(head_layers));
}

FusedMaskedMlp::~FusedMaskedMlp() = default;

void FusedMaskedMlp::Forward(const float* x, int64_t batch, std::span<float* const> head_outputs) {
  mlp_->Forward(x, batch, head_outputs);
}

void FusedMaskedMlp::Backward(std::span<const float* const> head_output_grads) {
  mlp_->Backward(head_output_grads);
}

void FusedMaskedMlp::Layer::Refresh() {
  MaskedLayer& layer = *layer_;
  const int t = layer.task();
  const bool combination = layer.UsesCombination();
  const torch::Tensor& own = layer.scores()[static_cast<size_t>(t)];
  // Rebuilt by the layer when an earlier task's scores change; its address is part of the key.
  const float* previous = combination ? layer.PreviousScores().data_ptr<float>() : nullptr;
  const void* beta_data = combination ? layer.beta().data_ptr() : nullptr;
  const int64_t beta_version = combination ? layer.beta()._version() : -1;
  if (task_ == t && combination_ == combination && own_data_ == own.data_ptr() &&
      own_version_ == own._version() && beta_data_ == beta_data && beta_version_ == beta_version &&
      previous_ == previous) {
    return;
  }
  const int64_t n = out() * in();
  const float* own_p = own.data_ptr<float>();
  const float* source = own_p;
  if (combination) {
    // c = softmax(β[t, 0..t]) in double, used as float — as CombineScoresFunction.
    const float* beta_row = layer.beta().data_ptr<float>() + t * layer.beta().size(1);
    double top = beta_row[0];
    for (int j = 1; j <= t; ++j) top = std::max(top, static_cast<double>(beta_row[j]));
    double sum = 0.0;
    for (int j = 0; j <= t; ++j) sum += std::exp(static_cast<double>(beta_row[j]) - top);
    coefficients_.resize(static_cast<size_t>(t) + 1);
    for (int j = 0; j <= t; ++j) {
      coefficients_[static_cast<size_t>(j)] =
          static_cast<float>(std::exp(static_cast<double>(beta_row[j]) - top) / sum);
    }
    // S_eff = c_t·S_t + Σ_j c_j P_j (P stacked [t, n]) and W ⊙ g(S_eff) in one pass.
    small_matmul::CombinedMaskedWeight(coefficients_[static_cast<size_t>(t)], own_p, previous,
                                       coefficients_.data(), t, layer.weight().data_ptr<float>(), n,
                                       MaskFunctionOf(layer.options()), effective_weight_.data());
  } else {
    // A NaN score gives a zero mask entry here (LibTorch's path gives NaN), but a NaN can only
    // come from a non-finite gradient, which PPO's update stops at before it reaches the scores.
    nn::kernels::MaskedProduct(source, layer.weight().data_ptr<float>(), n,
                               MaskFunctionOf(layer.options()), effective_weight_.data());
  }
  task_ = t;
  combination_ = combination;
  own_data_ = own.data_ptr();
  own_version_ = own._version();
  beta_data_ = beta_data;
  beta_version_ = beta_version;
  previous_ = previous;
}

void FusedMaskedMlp::Layer::AccumulateParameterGradients() {
  MaskedLayer& layer = *layer_;
  const int t = layer.task();
  const int64_t n = out() * in();
  const torch::Tensor& own = layer.scores()[static_cast<size_t>(t)];
  float* grad = GradPointer(own, "the task's scores");
  const float* weight = layer.weight().data_ptr<float>();
  float* d = scratch_.data();  // ∂L/∂W_eff on entry, d = ∂L/∂W_eff ⊙ W after
  if (!combination_) {
    nn::kernels::StraightThroughAccumulate(d, weight, 1.0f, grad, n);
    return;
  }
  nn::kernels::StraightThroughAccumulate(d, weight, coefficients_[static_cast<size_t>(t)], grad, n);
  dots_.resize(static_cast<size_t>(t) + 1);
  blas::Gemv(/*trans=*/false, t, n, 1.0f, previous_, d, 0.0f, dots_.data());
  dots_[static_cast<size_t>(t)] = blas::Dot(n, d, own.data_ptr<float>());
  AccumulateBetaGradient();
}

void FusedMaskedMlp::Layer::AccumulateGradients(const float* dy, const float* x, int64_t batch) {
  if (batch > small_matmul::kMaxRows) {
    FusedLayer::AccumulateGradients(dy, x, batch);  // G into scratch_, then the passes above
    return;
  }
  MaskedLayer& layer = *layer_;
  const int t = layer.task();
  const torch::Tensor& own = layer.scores()[static_cast<size_t>(t)];
  float* grad = GradPointer(own, "the task's scores");
  const float* weight = layer.weight().data_ptr<float>();
  if (!combination_) {
    small_matmul::MaskedWeightGradient(dy, x, batch, out(), in(), weight, 1.0f, grad, nullptr,
                                       nullptr, 0, nullptr, nullptr);
    return;
  }
  wide_dots_.resize(static_cast<size_t>(t) + 1);
  lanes_.resize(8 * (static_cast<size_t>(t) + 1) + static_cast<size_t>(in()));
  small_matmul::MaskedWeightGradient(
      dy, x, batch, out(), in(), weight, coefficients_[static_cast<size_t>(t)], grad,
      own.data_ptr<float>(), previous_, t, wide_dots_.data(), lanes_.data());
  dots_.resize(static_cast<size_t>(t) + 1);
  for (int j = 0; j <= t; ++j) {
    dots_[static_cast<size_t>(j)] = static_cast<float>(wide_dots_[static_cast<size_t>(j)]);
  }
  AccumulateBetaGradient();
}

void FusedMaskedMlp::Layer::AccumulateBetaGradient() {
  MaskedLayer& layer = *layer_;
  const int t = layer.task();
  double mean = 0.0;
  for (int j = 0; j <= t; ++j) {
    mean += static_cast<double>(coefficients_[static_cast<size_t>(j)]) *
            static_cast<double>(dots_[static_cast<size_t>(j)]);
  }
  float* beta_grad = GradPointer(layer.beta(), "beta") + t * layer.beta().size(1);
  for (int j = 0; j <= t; ++j) {
    beta_grad[j] += static_cast<float>(static_cast<double>(coefficients_[static_cast<size_t>(j)]) *
                                       (static_cast<double>(dots_[static_cast<size_t>(j)]) - mean));
  }
}

}  // namespace neuromod::nn
