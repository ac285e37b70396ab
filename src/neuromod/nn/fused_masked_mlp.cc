#include "neuromod/nn/fused_masked_mlp.h"

#include <algorithm>
#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/core/spin_team.h"
#include "neuromod/nn/blas.h"
#include "neuromod/nn/grad_buffer.h"
#include "neuromod/nn/kernels.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/nn/masked_layer.h"
#include "neuromod/nn/small_matmul.h"

namespace neuromod::nn {

namespace {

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
    Refresh(nullptr);
    return effective_weight_.data();
  }
  void PrepareWeight(SpinTeam& team) override { Refresh(&team); }
  void BeginGradients(int members) override;
  void AccumulateGradientRows(const float* dy, const float* x, int64_t batch, int64_t o_begin,
                              int64_t o_end, int member) override;
  void FinishGradients(SpinTeam& team) override;
  GradientTarget Gradients() override { return {scratch_.data(), /*accumulate=*/false, nullptr}; }
  void GradientsWritten() override { AccumulateParameterGradients(); }
  // Small batches: ∂L/∂W_eff is never stored; one pass forms it, the straight-through score
  // gradient and the combination's dot products (nn/small_matmul.h).
  void AccumulateGradients(const float* dy, const float* x, int64_t batch) override;

 private:
  // Rebuilds effective_weight_ if its key changed, split over `team` when given.
  void Refresh(SpinTeam* team);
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
  // The team path's gradient: pointers taken by BeginGradients, each row's partial dots, the
  // rows' in % 8 tails of d, one row of d per member.
  float* rows_grad_ = nullptr;
  const float* rows_own_ = nullptr;
  const float* rows_weight_ = nullptr;
  std::vector<float> row_sums_, row_tails_;
  std::vector<std::vector<float>> member_rows_;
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

void FusedMaskedMlp::Layer::Refresh(SpinTeam* team) {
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
    const float c_t = coefficients_[static_cast<size_t>(t)];
    const float* c = coefficients_.data();
    const float* w = layer.weight().data_ptr<float>();
    const kernels::MaskFunction f = MaskFunctionOf(layer.options());
    float* w_eff = effective_weight_.data();
    if (team == nullptr) {
      small_matmul::CombinedMaskedWeight(c_t, own_p, previous, c, t, w, n, f, w_eff);
    } else {
      team->Run([&](int member, int parts) {
        const auto [e0, e1] = Partition(n, member, parts, 16);
        small_matmul::CombinedMaskedWeightPart(c_t, own_p, previous, c, t, w, n, f, w_eff, e0, e1);
      });
    }
  } else {
    // A NaN score gives a zero mask entry here (LibTorch's path gives NaN), but a NaN can only
    // come from a non-finite gradient, which PPO's update stops at before it reaches the scores.
    const float* w = layer.weight().data_ptr<float>();
    const kernels::MaskFunction f = MaskFunctionOf(layer.options());
    float* w_eff = effective_weight_.data();
    if (team == nullptr) {
      nn::kernels::MaskedProduct(source, w, n, f, w_eff);
    } else {
      team->Run([&](int member, int parts) {
        const auto [e0, e1] = Partition(n, member, parts, 16);
        nn::kernels::MaskedProduct(source + e0, w + e0, e1 - e0, f, w_eff + e0);
      });
    }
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
  float* grad = ContiguousGradPointer(own, "fused masked MLP: ", "the task's scores");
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
  float* grad = ContiguousGradPointer(own, "fused masked MLP: ", "the task's scores");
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

void FusedMaskedMlp::Layer::BeginGradients(int members) {
  MaskedLayer& layer = *layer_;
  const torch::Tensor& own = layer.scores()[static_cast<size_t>(layer.task())];
  rows_grad_ = ContiguousGradPointer(own, "fused masked MLP: ", "the task's scores");
  rows_own_ = own.data_ptr<float>();
  rows_weight_ = layer.weight().data_ptr<float>();
  if (!combination_) return;
  if (member_rows_.size() < static_cast<size_t>(members))
    member_rows_.resize(static_cast<size_t>(members));
  for (auto& row : member_rows_) {
    if (row.size() < static_cast<size_t>(in())) row.resize(static_cast<size_t>(in()));
  }
  const size_t t = static_cast<size_t>(layer.task());
  const size_t tail = static_cast<size_t>(in() % 8);
  if (row_sums_.size() < static_cast<size_t>(out()) * (t + 1) * 8) {
    row_sums_.resize(static_cast<size_t>(out()) * (t + 1) * 8);
  }
  if (row_tails_.size() < static_cast<size_t>(out()) * tail) {
    row_tails_.resize(static_cast<size_t>(out()) * tail);
  }
}

void FusedMaskedMlp::Layer::AccumulateGradientRows(const float* dy, const float* x, int64_t batch,
                                                   int64_t o_begin, int64_t o_end, int member) {
  const int t = layer_->task();
  if (!combination_) {
    small_matmul::MaskedWeightGradientRows(dy, x, batch, out(), in(), rows_weight_, 1.0f,
                                           rows_grad_, nullptr, nullptr, 0, o_begin, o_end, nullptr,
                                           nullptr, nullptr);
    return;
  }
  small_matmul::MaskedWeightGradientRows(
      dy, x, batch, out(), in(), rows_weight_, coefficients_[static_cast<size_t>(t)], rows_grad_,
      rows_own_, previous_, t, o_begin, o_end, row_sums_.data(), row_tails_.data(),
      member_rows_[static_cast<size_t>(member)].data());
}

void FusedMaskedMlp::Layer::FinishGradients(SpinTeam& team) {
  if (!combination_) return;
  const int t = layer_->task();
  wide_dots_.resize(static_cast<size_t>(t) + 1);
  team.Run([&](int member, int parts) {
    const auto [j0, j1] = Partition(t + 1, member, parts);
    small_matmul::ReduceMaskedDots(row_sums_.data(), row_tails_.data(), rows_own_, previous_, out(),
                                   in(), t, static_cast<int>(j0), static_cast<int>(j1),
                                   wide_dots_.data());
  });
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
  float* beta_grad =
      ContiguousGradPointer(layer.beta(), "fused masked MLP: ", "beta") + t * layer.beta().size(1);
  for (int j = 0; j <= t; ++j) {
    beta_grad[j] += static_cast<float>(static_cast<double>(coefficients_[static_cast<size_t>(j)]) *
                                       (static_cast<double>(dots_[static_cast<size_t>(j)]) - mean));
  }
}

}  // namespace neuromod::nn
