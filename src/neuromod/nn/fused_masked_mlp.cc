#include "neuromod/nn/fused_masked_mlp.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/nn/blas.h"
#include "neuromod/nn/kernels.h"
#include "neuromod/nn/masked_layer.h"

namespace neuromod::nn {

namespace {

void Grow(std::vector<float>& v, int64_t n) {
  if (static_cast<int64_t>(v.size()) < n) v.resize(static_cast<size_t>(n));
}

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

FusedMaskedMlp::FusedMaskedMlp(std::vector<MaskedLayer*> trunk, std::vector<MaskedLayer*> heads) {
  NEUROMOD_CHECK(!trunk.empty() && !heads.empty(), "fused masked MLP needs a trunk and heads");
  auto make = [](MaskedLayer* layer) {
    NEUROMOD_CHECK(layer != nullptr && layer->weight().dim() == 2,
                   "fused masked MLP: layers must be linear");
    Layer l;
    l.layer = layer;
    l.out = layer->weight().size(0);
    l.in = layer->weight().size(1);
    l.effective_weight.resize(static_cast<size_t>(l.out * l.in));
    l.scratch.resize(static_cast<size_t>(l.out * l.in));
    return l;
  };
  for (MaskedLayer* layer : trunk) trunk_.push_back(make(layer));
  for (MaskedLayer* layer : heads) heads_.push_back(make(layer));
  for (size_t i = 1; i < trunk_.size(); ++i) {
    NEUROMOD_CHECK(trunk_[i].in == trunk_[i - 1].out, "fused masked MLP: trunk shapes differ");
  }
  for (const Layer& h : heads_) {
    NEUROMOD_CHECK(h.in == trunk_.back().out, "fused masked MLP: head input size differs");
  }
  activations_.resize(trunk_.size());
}

void FusedMaskedMlp::Refresh(Layer& l) {
  MaskedLayer& layer = *l.layer;
  const int t = layer.task();
  const bool combination = layer.UsesCombination();
  const torch::Tensor& own = layer.scores()[static_cast<size_t>(t)];
  // Rebuilt by the layer when an earlier task's scores change; its address is part of the key.
  const float* previous = combination ? layer.PreviousScores().data_ptr<float>() : nullptr;
  const void* beta_data = combination ? layer.beta().data_ptr() : nullptr;
  const int64_t beta_version = combination ? layer.beta()._version() : -1;
  if (l.task == t && l.combination == combination && l.own_data == own.data_ptr() &&
      l.own_version == own._version() && l.beta_data == beta_data &&
      l.beta_version == beta_version && l.previous == previous) {
    return;
  }
  const int64_t n = l.out * l.in;
  const float* own_p = own.data_ptr<float>();
  const float* source = own_p;
  if (combination) {
    // c = softmax(β[t, 0..t]) in double, used as float — as CombineScoresFunction.
    const float* beta_row = layer.beta().data_ptr<float>() + t * layer.beta().size(1);
    double top = beta_row[0];
    for (int j = 1; j <= t; ++j) top = std::max(top, static_cast<double>(beta_row[j]));
    double sum = 0.0;
    for (int j = 0; j <= t; ++j) sum += std::exp(static_cast<double>(beta_row[j]) - top);
    l.coefficients.resize(static_cast<size_t>(t) + 1);
    for (int j = 0; j <= t; ++j) {
      l.coefficients[static_cast<size_t>(j)] =
          static_cast<float>(std::exp(static_cast<double>(beta_row[j]) - top) / sum);
    }
    const float c_t = l.coefficients[static_cast<size_t>(t)];
    float* s = l.scratch.data();
    nn::kernels::Scale(c_t, own_p, n, s);
    // S_eff += Pᵀ c[0..t−1] with P stacked [t, n].
    blas::Gemv(/*trans=*/true, t, n, 1.0f, previous, l.coefficients.data(), 1.0f, s);
    source = s;
  }
  // A NaN score gives a zero mask entry here (LibTorch's path gives NaN), but a NaN can only come
  // from a non-finite gradient, which PPO's update stops at before it reaches the scores.
  nn::kernels::MaskedProduct(source, layer.weight().data_ptr<float>(), n,
                             MaskFunctionOf(layer.options()), l.effective_weight.data());
  l.task = t;
  l.combination = combination;
  l.own_data = own.data_ptr();
  l.own_version = own._version();
  l.beta_data = beta_data;
  l.beta_version = beta_version;
  l.previous = previous;
}

void FusedMaskedMlp::Forward(const float* x, int64_t batch, std::span<float* const> head_outputs) {
  NEUROMOD_CHECK(batch > 0, "fused masked MLP: empty batch");
  NEUROMOD_CHECK(head_outputs.size() == heads_.size(), "fused masked MLP: expected ", heads_.size(),
                 " head outputs");
  batch_ = batch;
  const int64_t in0 = trunk_.front().in;
  Grow(input_, batch * in0);
  std::copy(x, x + batch * in0, input_.begin());
  const float* h = input_.data();
  for (size_t i = 0; i < trunk_.size(); ++i) {
    Layer& l = trunk_[i];
    Refresh(l);
    std::vector<float>& y = activations_[i];
    Grow(y, batch * l.out);
    blas::Gemm(false, true, batch, l.out, l.in, 1.0f, h, l.in, l.effective_weight.data(), l.in,
               0.0f, y.data(), l.out);
    nn::kernels::ReluInPlace(y.data(), batch * l.out);
    h = y.data();
  }
  for (size_t k = 0; k < heads_.size(); ++k) {
    Layer& l = heads_[k];
    Refresh(l);
    blas::Gemm(false, true, batch, l.out, l.in, 1.0f, h, l.in, l.effective_weight.data(), l.in,
               0.0f, head_outputs[k], l.out);
  }
}

void FusedMaskedMlp::AccumulateParameterGradients(Layer& l) {
  MaskedLayer& layer = *l.layer;
  const int t = layer.task();
  const int64_t n = l.out * l.in;
  const torch::Tensor& own = layer.scores()[static_cast<size_t>(t)];
  float* grad = GradPointer(own, "the task's scores");
  const float* weight = layer.weight().data_ptr<float>();
  float* d = l.scratch.data();  // ∂L/∂W_eff on entry, d = ∂L/∂W_eff ⊙ W after
  if (!l.combination) {
    nn::kernels::StraightThroughAccumulate(d, weight, 1.0f, grad, n);
    return;
  }
  nn::kernels::StraightThroughAccumulate(d, weight, l.coefficients[static_cast<size_t>(t)], grad,
                                         n);
  l.dots.resize(static_cast<size_t>(t) + 1);
  blas::Gemv(/*trans=*/false, t, n, 1.0f, l.previous, d, 0.0f, l.dots.data());
  l.dots[static_cast<size_t>(t)] = blas::Dot(n, d, own.data_ptr<float>());
  double mean = 0.0;
  for (int j = 0; j <= t; ++j) {
    mean += static_cast<double>(l.coefficients[static_cast<size_t>(j)]) *
            static_cast<double>(l.dots[static_cast<size_t>(j)]);
  }
  float* beta_grad = GradPointer(layer.beta(), "beta") + t * layer.beta().size(1);
  for (int j = 0; j <= t; ++j) {
    beta_grad[j] +=
        static_cast<float>(static_cast<double>(l.coefficients[static_cast<size_t>(j)]) *
                           (static_cast<double>(l.dots[static_cast<size_t>(j)]) - mean));
  }
}

void FusedMaskedMlp::Backward(std::span<const float* const> head_output_grads) {
  NEUROMOD_CHECK(batch_ > 0, "fused masked MLP: Backward without Forward");
  NEUROMOD_CHECK(head_output_grads.size() == heads_.size(), "fused masked MLP: expected ",
                 heads_.size(), " head gradients");
  const int64_t batch = batch_;
  const int64_t hidden = trunk_.back().out;
  Grow(grad_hidden_, batch * hidden);
  const float* h_last = activations_.back().data();
  for (size_t k = 0; k < heads_.size(); ++k) {
    Layer& l = heads_[k];
    // ∂L/∂W_eff = dYᵀ·h; ∂L/∂h (+)= dY·W_eff.
    blas::Gemm(true, false, l.out, l.in, batch, 1.0f, head_output_grads[k], l.out, h_last, l.in,
               0.0f, l.scratch.data(), l.in);
    blas::Gemm(false, false, batch, l.in, l.out, 1.0f, head_output_grads[k], l.out,
               l.effective_weight.data(), l.in, k == 0 ? 0.0f : 1.0f, grad_hidden_.data(), l.in);
    AccumulateParameterGradients(l);
  }
  for (size_t i = trunk_.size(); i-- > 0;) {
    Layer& l = trunk_[i];
    const std::vector<float>& y = activations_[i];
    float* dz = grad_hidden_.data();
    nn::kernels::ReluBackwardInPlace(y.data(), dz, batch * l.out);
    const float* x = i == 0 ? input_.data() : activations_[i - 1].data();
    blas::Gemm(true, false, l.out, l.in, batch, 1.0f, dz, l.out, x, l.in, 0.0f, l.scratch.data(),
               l.in);
    if (i > 0) {
      Grow(grad_hidden_next_, batch * l.in);
      blas::Gemm(false, false, batch, l.in, l.out, 1.0f, dz, l.out, l.effective_weight.data(), l.in,
                 0.0f, grad_hidden_next_.data(), l.in);
    }
    AccumulateParameterGradients(l);
    if (i > 0) std::swap(grad_hidden_, grad_hidden_next_);
  }
}

}  // namespace neuromod::nn
