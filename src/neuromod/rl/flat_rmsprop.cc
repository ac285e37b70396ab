#include "neuromod/rl/flat_rmsprop.h"

#include <algorithm>
#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/core/spin_team.h"
#include "neuromod/nn/kernels.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::rl {

FlatRmsprop::FlatRmsprop(std::vector<torch::Tensor> params, RmspropOptions options)
    : params_(std::move(params)), options_(options) {
  NEUROMOD_CHECK(!params_.empty(), "FlatRmsprop needs parameters");
  int64_t total = 0;
  for (const auto& p : params_) {
    NEUROMOD_CHECK(p.scalar_type() == torch::kFloat, "FlatRmsprop: float32 parameters only");
    offsets_.push_back(total);
    total += p.numel();
  }
  torch::NoGradGuard no_grad;
  flat_ = torch::empty({total});
  flat_grad_ = torch::zeros({total});
  square_avg_ = torch::zeros({total});
  for (size_t i = 0; i < params_.size(); ++i) {
    auto& p = params_[i];
    const auto sizes = p.sizes().vec();
    flat_.narrow(0, offsets_[i], p.numel()).copy_(p.reshape({-1}));
    p.set_(flat_.storage(), offsets_[i], sizes, torch::empty(sizes).strides());
    p.mutable_grad() = flat_grad_.narrow(0, offsets_[i], p.numel()).view(sizes);
  }
}

void FlatRmsprop::ZeroGrad() {
  if (team_ == nullptr || team_->size() == 1) {
    flat_grad_.zero_();
    return;
  }
  float* g = flat_grad_.data_ptr<float>();
  const int64_t n = flat_grad_.numel();
  team_->Run([&](int member, int parts) {
    const auto [e0, e1] = Partition(n, member, parts, 16);
    std::fill(g + e0, g + e1, 0.0f);
  });
}

bool FlatRmsprop::GradientsBound() const {
  for (size_t i = 0; i < params_.size(); ++i) {
    const auto& g = params_[i].grad();
    if (!g.defined()) return false;
    if (g.data_ptr<float>() != flat_grad_.data_ptr<float>() + offsets_[i]) return false;
  }
  return true;
}

double FlatRmsprop::GradNorm() const {
  return std::sqrt(nn::kernels::SumOfSquares(flat_grad_.data_ptr<float>(), flat_grad_.numel()));
}

double FlatRmsprop::ClipGradNorm(double max_norm) {
  const double norm = GradNorm();
  ClipGradNorm(max_norm, norm);
  return norm;
}

void FlatRmsprop::ClipGradNorm(double max_norm, double norm) {
  const double coef = max_norm / (norm + 1e-6);
  if (coef >= 1.0) return;
  const float c = static_cast<float>(coef);
  float* g = flat_grad_.data_ptr<float>();
  const int64_t n = flat_grad_.numel();
  if (team_ == nullptr) {
    for (int64_t e = 0; e < n; ++e) g[e] *= c;
    return;
  }
  team_->Run([&](int member, int parts) {
    const auto [e0, e1] = Partition(n, member, parts, 16);
    for (int64_t e = e0; e < e1; ++e) g[e] *= c;
  });
}

void FlatRmsprop::Step() {
  const float* g = flat_grad_.data_ptr<float>();
  const float alpha = static_cast<float>(options_.alpha());
  const float eps = static_cast<float>(options_.eps());
  const float lr = static_cast<float>(options_.lr());
  float* v = square_avg_.data_ptr<float>();
  float* theta = flat_.data_ptr<float>();
  const int64_t n = flat_.numel();
  if (team_ == nullptr) {
    nn::kernels::RmspropStep(g, alpha, eps, lr, v, theta, n);
  } else {
    team_->Run([&](int member, int parts) {
      const auto [e0, e1] = Partition(n, member, parts, 16);
      nn::kernels::RmspropStep(g + e0, alpha, eps, lr, v + e0, theta + e0, e1 - e0);
    });
  }
  MarkParamsModified();
}

void FlatRmsprop::MarkParamsModified() {
  for (const auto& p : params_) torch::autograd::impl::bump_version(p);
}

void FlatRmsprop::InheritState(const FlatRmsprop& other) {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < params_.size(); ++i) {
    for (size_t j = 0; j < other.params_.size(); ++j) {
      if (params_[i].unsafeGetTensorImpl() != other.params_[j].unsafeGetTensorImpl()) continue;
      square_avg_.narrow(0, offsets_[i], params_[i].numel())
          .copy_(other.square_avg_.narrow(0, other.offsets_[j], params_[i].numel()));
    }
  }
}

void FlatRmsprop::Save(torch::serialize::OutputArchive& archive) const {
  archive.write("square_avg", square_avg_, /*is_buffer=*/true);
}

void FlatRmsprop::Load(torch::serialize::InputArchive& archive) {
  torch::Tensor v;
  archive.read("square_avg", v, /*is_buffer=*/true);
  if (!v.defined() || v.sizes() != square_avg_.sizes() ||
      v.scalar_type() != square_avg_.scalar_type()) {
    throw RuntimeFailure(internal::Concat("optimiser state 'square_avg' holds ",
                                          v.defined() ? v.numel() : 0, " values; the network has ",
                                          square_avg_.numel(), " parameters"));
  }
  torch::NoGradGuard no_grad;
  square_avg_.copy_(v);
}

}  // namespace neuromod::rl
