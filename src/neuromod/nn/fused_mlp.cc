#include "neuromod/nn/fused_mlp.h"

#include <algorithm>

#include "neuromod/core/error.h"
#include "neuromod/core/spin_team.h"
#include "neuromod/nn/blas.h"
#include "neuromod/nn/grad_buffer.h"
#include "neuromod/nn/kernels.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/nn/small_matmul.h"

namespace neuromod::nn {

namespace {

void Grow(std::vector<float>& v, int64_t n) {
  if (static_cast<int64_t>(v.size()) < n) v.resize(static_cast<size_t>(n));
}

}  // namespace

DenseFusedLayer::DenseFusedLayer(const at::Tensor& weight, const at::Tensor& bias)
    : FusedLayer(weight.size(0), weight.dim() == 2 ? weight.size(1) : 0),
      weight_(weight),
      bias_(bias) {
  NEUROMOD_CHECK(weight.dim() == 2 && weight.scalar_type() == torch::kFloat,
                 "dense fused layer: the weight must be a float32 matrix");
  NEUROMOD_CHECK(
      bias.dim() == 1 && bias.size(0) == weight.size(0) && bias.scalar_type() == torch::kFloat,
      "dense fused layer: the bias must be a float32 vector of ", weight.size(0));
}

const float* DenseFusedLayer::Weight() {
  NEUROMOD_CHECK(weight_.is_contiguous(), "dense fused layer: weight not contiguous");
  return weight_.data_ptr<float>();
}

const float* DenseFusedLayer::Bias() {
  NEUROMOD_CHECK(bias_.is_contiguous(), "dense fused layer: bias not contiguous");
  return bias_.data_ptr<float>();
}

FusedLayer::GradientTarget DenseFusedLayer::Gradients() {
  return {ContiguousGradPointer(weight_, "fused MLP: the ", "weight"), /*accumulate=*/true,
          ContiguousGradPointer(bias_, "fused MLP: the ", "bias")};
}

FusedMlp::FusedMlp(std::vector<FusedLayer*> trunk, std::vector<FusedLayer*> heads)
    : trunk_(std::move(trunk)) {
  NEUROMOD_CHECK(!trunk_.empty(), "fused MLP needs a trunk");
  for (size_t i = 0; i < trunk_.size(); ++i) {
    NEUROMOD_CHECK(trunk_[i] != nullptr, "fused MLP: null trunk layer");
    NEUROMOD_CHECK(i == 0 || trunk_[i]->in() == trunk_[i - 1]->out(),
                   "fused MLP: trunk shapes differ");
  }
  activations_.resize(trunk_.size());
  CheckHeads(heads);
  heads_ = std::move(heads);
}

void FusedMlp::CheckHeads(const std::vector<FusedLayer*>& heads) const {
  NEUROMOD_CHECK(!heads.empty(), "fused MLP needs heads");
  NEUROMOD_CHECK(heads_.empty() || heads.size() == heads_.size(), "fused MLP: expected ",
                 heads_.size(), " heads");
  for (const FusedLayer* h : heads) {
    NEUROMOD_CHECK(h != nullptr && h->in() == trunk_.back()->out(),
                   "fused MLP: head input size differs");
  }
}

void FusedMlp::SetHeads(std::vector<FusedLayer*> heads) {
  CheckHeads(heads);
  heads_ = std::move(heads);
  batch_ = 0;  // a Backward needs a Forward through these heads
}

void FusedLayer::AccumulateGradients(const float* dy, const float* x, int64_t batch) {
  const GradientTarget target = Gradients();
  // ∂L/∂W = dYᵀ·x; ∂L/∂b = Σ_rows dY.
  if (batch <= small_matmul::kMaxRows) {
    small_matmul::WeightGradient(dy, x, batch, out(), in(), target.accumulate, target.weight);
  } else {
    blas::Gemm(true, false, out(), in(), batch, 1.0f, dy, out(), x, in(),
               target.accumulate ? 1.0f : 0.0f, target.weight, in());
  }
  if (target.bias != nullptr) kernels::AddColumnSums(dy, batch, out(), target.bias);
  GradientsWritten();
}

void FusedLayer::BeginGradients(int members) {
  (void)members;
  rows_target_ = Gradients();
}

void FusedLayer::AccumulateGradientRows(const float* dy, const float* x, int64_t batch,
                                        int64_t o_begin, int64_t o_end, int member) {
  (void)member;
  const GradientTarget& target = rows_target_;
  small_matmul::WeightGradientRows(dy, x, batch, out(), in(), target.accumulate, target.weight,
                                   o_begin, o_end);
  if (target.bias == nullptr) return;
  // kernels::AddColumnSums on the columns [o_begin, o_end): rows added in order.
  for (int64_t r = 0; r < batch; ++r) {
    const float* row = dy + r * out();
    for (int64_t c = o_begin; c < o_end; ++c) target.bias[c] += row[c];
  }
}

namespace {
// Part boundaries at multiples of 16 floats (one cache line), so members do not share lines.
constexpr int64_t kPartAlign = 16;
}  // namespace

bool FusedMlp::UseTeam(int64_t batch) const {
  return team_ != nullptr && team_->size() > 1 && batch <= small_matmul::kMaxRows;
}

void FusedMlp::ForwardTeam(int64_t batch, std::span<float* const> head_outputs) {
  SpinTeam& team = *team_;
  const float* h = input_.data();
  for (size_t i = 0; i < trunk_.size(); ++i) {
    FusedLayer& l = *trunk_[i];
    l.PrepareWeight(team);
    const float* w = l.Weight();
    const float* b = l.Bias();
    const int64_t out = l.out(), in = l.in();
    std::vector<float>& y = activations_[i];
    Grow(y, batch * out);
    float* yp = y.data();
    team.Run([&](int member, int parts) {
      const auto [o0, o1] = Partition(out, member, parts, kPartAlign);
      if (o0 == o1) return;
      small_matmul::ForwardColumns(h, batch, in, w, out, b, yp, o0, o1);
      for (int64_t r = 0; r < batch; ++r) kernels::ReluInPlace(yp + r * out + o0, o1 - o0);
    });
    h = yp;
  }
  for (size_t k = 0; k < heads_.size(); ++k) {
    heads_[k]->PrepareWeight(team);
    Linear(*heads_[k], h, batch, head_outputs[k]);
  }
}

void FusedMlp::BackwardTrunkTeam() {
  SpinTeam& team = *team_;
  const int64_t batch = batch_;
  for (size_t i = trunk_.size(); i-- > 0;) {
    FusedLayer& l = *trunk_[i];
    float* dz = grad_hidden_.data();
    kernels::ReluBackwardInPlace(activations_[i].data(), dz, batch * l.out());
    const float* x = i == 0 ? input_.data() : activations_[i - 1].data();
    const float* w = l.Weight();
    const int64_t out = l.out(), in = l.in();
    float* dx = nullptr;
    if (i > 0) {
      Grow(grad_hidden_next_, batch * in);
      dx = grad_hidden_next_.data();
    }
    l.BeginGradients(team.size());
    team.Run([&](int member, int parts) {
      const auto [o0, o1] = Partition(out, member, parts, kPartAlign);
      if (o0 < o1) l.AccumulateGradientRows(dz, x, batch, o0, o1, member);
      if (dx == nullptr) return;
      const auto [i0, i1] = Partition(in, member, parts, kPartAlign);
      if (i0 < i1) small_matmul::InputGradientColumns(dz, batch, out, w, in, false, dx, i0, i1);
    });
    l.FinishGradients(team);
    if (i > 0) std::swap(grad_hidden_, grad_hidden_next_);
  }
}

void FusedMlp::Linear(FusedLayer& layer, const float* x, int64_t batch, float* y) {
  const float* weight = layer.Weight();
  const float* bias = layer.Bias();
  const int64_t out = layer.out();
  if (batch <= small_matmul::kMaxRows) {
    small_matmul::Forward(x, batch, layer.in(), weight, out, bias, y);
    return;
  }
  if (bias != nullptr) {
    for (int64_t r = 0; r < batch; ++r) std::copy(bias, bias + out, y + r * out);
  }
  blas::Gemm(false, true, batch, out, layer.in(), 1.0f, x, layer.in(), weight, layer.in(),
             bias != nullptr ? 1.0f : 0.0f, y, out);
}

void FusedMlp::Forward(const float* x, int64_t batch, std::span<float* const> head_outputs) {
  NEUROMOD_CHECK(batch > 0, "fused MLP: empty batch");
  NEUROMOD_CHECK(head_outputs.size() == heads_.size(), "fused MLP: expected ", heads_.size(),
                 " head outputs");
  batch_ = batch;
  const int64_t in0 = trunk_.front()->in();
  Grow(input_, batch * in0);
  std::copy(x, x + batch * in0, input_.begin());
  if (UseTeam(batch)) {
    ForwardTeam(batch, head_outputs);
    return;
  }
  const float* h = input_.data();
  for (size_t i = 0; i < trunk_.size(); ++i) {
    std::vector<float>& y = activations_[i];
    Grow(y, batch * trunk_[i]->out());
    Linear(*trunk_[i], h, batch, y.data());
    kernels::ReluInPlace(y.data(), batch * trunk_[i]->out());
    h = y.data();
  }
  for (size_t k = 0; k < heads_.size(); ++k) Linear(*heads_[k], h, batch, head_outputs[k]);
}

void FusedMlp::InputGradient(FusedLayer& layer, const float* dy, int64_t batch, bool accumulate,
                             float* dx) {
  // ∂L/∂x (+)= dY·W.
  if (batch <= small_matmul::kMaxRows) {
    small_matmul::InputGradient(dy, batch, layer.out(), layer.Weight(), layer.in(), accumulate, dx);
    return;
  }
  blas::Gemm(false, false, batch, layer.in(), layer.out(), 1.0f, dy, layer.out(), layer.Weight(),
             layer.in(), accumulate ? 1.0f : 0.0f, dx, layer.in());
}

void FusedMlp::Backward(std::span<const float* const> head_output_grads) {
  NEUROMOD_CHECK(batch_ > 0, "fused MLP: Backward without Forward");
  NEUROMOD_CHECK(head_output_grads.size() == heads_.size(), "fused MLP: expected ", heads_.size(),
                 " head gradients");
  const int64_t batch = batch_;
  const int64_t hidden = trunk_.back()->out();
  Grow(grad_hidden_, batch * hidden);
  const float* h_last = activations_.back().data();
  // The weights are those of the last Forward (the layers' caches are still valid: nothing has
  // changed the parameters since). The heads are small and stay on the calling thread.
  for (size_t k = 0; k < heads_.size(); ++k) {
    FusedLayer& l = *heads_[k];
    l.AccumulateGradients(head_output_grads[k], h_last, batch);
    InputGradient(l, head_output_grads[k], batch, /*accumulate=*/k > 0, grad_hidden_.data());
  }
  if (UseTeam(batch)) {
    BackwardTrunkTeam();
    return;
  }
  for (size_t i = trunk_.size(); i-- > 0;) {
    FusedLayer& l = *trunk_[i];
    float* dz = grad_hidden_.data();
    kernels::ReluBackwardInPlace(activations_[i].data(), dz, batch * l.out());
    const float* x = i == 0 ? input_.data() : activations_[i - 1].data();
    l.AccumulateGradients(dz, x, batch);
    if (i > 0) {
      Grow(grad_hidden_next_, batch * l.in());
      InputGradient(l, dz, batch, /*accumulate=*/false, grad_hidden_next_.data());
      std::swap(grad_hidden_, grad_hidden_next_);
    }
  }
}

}  // namespace neuromod::nn
