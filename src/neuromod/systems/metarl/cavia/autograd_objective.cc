#include "neuromod/systems/metarl/cavia/autograd_objective.h"

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::metarl {
namespace {

torch::Tensor FromVector(const std::vector<float>& v, std::vector<int64_t> shape,
                         torch::Dtype dtype) {
  return torch::from_blob(const_cast<float*>(v.data()), shape, torch::kFloat32).to(dtype).clone();
}

}  // namespace

AutogradMetaObjective::AutogradMetaObjective(MetaPolicy policy, std::span<const float> theta,
                                             const std::vector<TaskPass>& tasks,
                                             const MetaObjectiveOptions& options,
                                             torch::Dtype dtype)
    : policy_(std::move(policy)), options_(options), dtype_(dtype) {
  theta_old_ = torch::from_blob(const_cast<float*>(theta.data()),
                                {static_cast<int64_t>(theta.size())}, torch::kFloat32)
                   .to(dtype)
                   .clone();
  for (const TaskPass& t : tasks) {
    pre_.push_back(MakeBatch(t.pre, t.pre_advantages));
    post_.push_back(MakeBatch(t.post, t.post_advantages));
  }
}

AutogradMetaObjective::Batch AutogradMetaObjective::MakeBatch(
    const TaskRollouts& r, const std::vector<float>& advantages) const {
  Batch b;
  b.obs = FromVector(r.observations, {r.steps, r.batch, r.obs_dim}, dtype_);
  b.actions = FromVector(r.actions, {r.steps, r.batch, r.action_values}, dtype_);
  b.mask = FromVector(r.mask, {r.steps, r.batch}, dtype_);
  b.advantages = FromVector(advantages, {r.steps, r.batch}, dtype_);
  return b;
}

rl::ActionDistribution AutogradMetaObjective::Policy(const Batch& b, const torch::Tensor& theta,
                                                     const torch::Tensor& context) {
  const int64_t t = b.obs.size(0), n = b.obs.size(1);
  auto d = policy_->Forward(b.obs.reshape({t * n, -1}), context, theta);
  if (d.kind == rl::DistributionKind::kCategorical) {
    d.logits = d.logits.reshape({t, n, -1});
  } else {
    d.mean = d.mean.reshape({t, n, -1});
  }
  return d;
}

torch::Tensor AutogradMetaObjective::LogProb(const rl::ActionDistribution& d,
                                             const Batch& b) const {
  if (d.kind == rl::DistributionKind::kCategorical) {
    return d.LogProb(b.actions.squeeze(2).to(torch::kLong));
  }
  return d.LogProb(b.actions);  // summed over action dimensions
}

AutogradMetaObjective::Adapted AutogradMetaObjective::Adapt(const torch::Tensor& theta,
                                                            size_t task) {
  const Batch& b = pre_[task];
  const int64_t ctx = policy_->layout().spec().context_dim;
  Adapted a;
  if (options_.algorithm == MetaAlgorithm::kCavia) {
    // reset_context(); inner_loss; update_params on the context with create_graph.
    const torch::Tensor context = torch::zeros({ctx}, torch::dtype(dtype_).requires_grad(true));
    const auto pi = Policy(b, theta, context);
    a.inner_loss = -rl::WeightedTimeMean(LogProb(pi, b) * b.advantages, b.mask);
    const auto g = torch::autograd::grad({a.inner_loss}, {context}, {}, true, true)[0];
    a.theta = theta;
    a.context = context - options_.fast_lr * g;
  } else {
    const auto pi = Policy(b, theta, torch::Tensor());
    a.inner_loss = -rl::WeightedTimeMean(LogProb(pi, b) * b.advantages, b.mask);
    const auto g = torch::autograd::grad({a.inner_loss}, {theta}, {}, true, true)[0];
    a.theta = theta - options_.fast_lr * g;
  }
  return a;
}

AutogradMetaObjective::Surrogate AutogradMetaObjective::Evaluate(const torch::Tensor& theta,
                                                                 bool record_old) {
  std::vector<torch::Tensor> losses, kls;
  if (record_old) old_.clear();
  for (size_t i = 0; i < post_.size(); ++i) {
    const Adapted a = Adapt(theta, i);
    const Batch& b = post_[i];
    const auto pi = Policy(b, a.theta, a.context);
    if (record_old) old_.push_back(pi.Detached());
    const auto& old = old_[i];
    const torch::Tensor ratio = torch::exp(LogProb(pi, b) - LogProb(old, b));
    losses.push_back(-rl::WeightedTimeMean(ratio * b.advantages, b.mask));
    kls.push_back(rl::WeightedTimeMean(rl::KlDivergence(pi, old), b.mask));
  }
  return {torch::stack(losses).mean(), torch::stack(kls).mean()};
}

torch::Tensor AutogradMetaObjective::KlOnly(const torch::Tensor& theta) {
  std::vector<torch::Tensor> kls;
  for (size_t i = 0; i < post_.size(); ++i) {
    const Adapted a = Adapt(theta, i);
    const auto pi = Policy(post_[i], a.theta, a.context);
    kls.push_back(rl::WeightedTimeMean(rl::KlDivergence(pi, pi.Detached()), post_[i].mask));
  }
  return torch::stack(kls).mean();
}

double AutogradMetaObjective::LossAndGradient(std::span<float> gradient) {
  const torch::Tensor theta = theta_old_.clone().requires_grad_(true);
  const Surrogate s = Evaluate(theta, true);
  const torch::Tensor g = torch::autograd::grad({s.loss}, {theta})[0].to(torch::kFloat32);
  std::copy_n(g.contiguous().data_ptr<float>(), gradient.size(), gradient.begin());
  return s.loss.item<double>();
}

void AutogradMetaObjective::KlHessianVectorProduct(std::span<const float> v, std::span<float> out) {
  const torch::Tensor theta = theta_old_.clone().requires_grad_(true);
  const torch::Tensor kl = KlOnly(theta);
  const auto g = torch::autograd::grad({kl}, {theta}, {}, true, true)[0];
  const torch::Tensor vt = torch::from_blob(const_cast<float*>(v.data()),
                                            {static_cast<int64_t>(v.size())}, torch::kFloat32)
                               .to(dtype_);
  const auto hv = torch::autograd::grad({(g * vt).sum()}, {theta})[0].to(torch::kFloat32);
  std::copy_n(hv.contiguous().data_ptr<float>(), out.size(), out.begin());
}

rl::TrpoEvaluation AutogradMetaObjective::Evaluate(std::span<const float> theta) {
  NEUROMOD_CHECK(!old_.empty(), "autograd objective: LossAndGradient first");
  torch::NoGradGuard no_grad;
  // adapt() still needs gradients for the inner step.
  torch::AutoGradMode grad_mode(true);
  const torch::Tensor t = torch::from_blob(const_cast<float*>(theta.data()),
                                           {static_cast<int64_t>(theta.size())}, torch::kFloat32)
                              .to(dtype_)
                              .clone()
                              .requires_grad_(options_.algorithm == MetaAlgorithm::kMaml);
  const Surrogate s = Evaluate(t, false);
  return {s.loss.item<double>(), s.kl.item<double>()};
}

}  // namespace neuromod::metarl
