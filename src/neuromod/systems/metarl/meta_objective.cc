#include "neuromod/systems/metarl/meta_objective.h"

#include <algorithm>
#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/rl/conjugate_gradient.h"

namespace neuromod::metarl {

MetaAlgorithm ParseMetaAlgorithm(const std::string& name) {
  if (name == "cavia") return MetaAlgorithm::kCavia;
  if (name == "maml") return MetaAlgorithm::kMaml;
  throw UsageError("unknown meta-learning algorithm '" + name + "'; allowed: cavia, maml");
}

std::string MetaAlgorithmName(MetaAlgorithm algorithm) {
  return algorithm == MetaAlgorithm::kCavia ? "cavia" : "maml";
}

HvpMode ParseHvpMode(const std::string& name) {
  if (name == "exact") return HvpMode::kExact;
  if (name == "finite-difference") return HvpMode::kFiniteDifference;
  throw UsageError("unknown Hessian-vector product '" + name +
                   "'; allowed: exact, finite-difference");
}

std::string HvpModeName(HvpMode mode) {
  return mode == HvpMode::kExact ? "exact" : "finite-difference";
}

MixedTerm ParseMixedTerm(const std::string& name) {
  if (name == "auto") return MixedTerm::kAuto;
  if (name == "explicit") return MixedTerm::kExplicit;
  if (name == "operator") return MixedTerm::kOperator;
  throw UsageError("unknown mixed-term mode '" + name + "'; allowed: auto, explicit, operator");
}

std::string MixedTermName(MixedTerm mode) {
  switch (mode) {
    case MixedTerm::kAuto:
      return "auto";
    case MixedTerm::kExplicit:
      return "explicit";
    case MixedTerm::kOperator:
      return "operator";
  }
  return "?";
}

double InnerStep(MlpEngine& engine, const PolicyHead& head, const float* theta,
                 const float* context, const PackedRows& rows, MetaAlgorithm algorithm, double lr,
                 MlpActivations& act, std::vector<float>& adapted, InnerWorkspace& workspace,
                 bool keep_deltas) {
  const MlpLayout& layout = engine.layout();
  const int64_t p = layout.size(), ctx = layout.spec().context_dim;
  const bool cavia = algorithm == MetaAlgorithm::kCavia;
  NEUROMOD_CHECK(!cavia || ctx > 0, "CAVIA needs a policy with context parameters");
  engine.Forward(theta, cavia ? context : nullptr, rows.obs.data(), rows.rows, act);
  std::vector<float>& d_out = workspace.d_out;
  std::vector<float>& grad = workspace.grad;
  std::vector<double>& log_prob = workspace.log_prob;
  d_out.resize(static_cast<size_t>(rows.rows * layout.out_dim()));
  grad.assign(static_cast<size_t>(cavia ? ctx : p), 0.0f);
  head.LogProbGradient(act.out.data(), rows.actions.data(), rows.coef.data(), rows.rows, theta,
                       d_out.data(), cavia ? nullptr : grad.data());
  engine.Backward(theta, act, d_out.data(), cavia ? nullptr : grad.data(),
                  cavia ? grad.data() : nullptr, keep_deltas);
  log_prob.resize(static_cast<size_t>(rows.rows));
  head.LogProb(act.out.data(), rows.actions.data(), rows.rows, theta, log_prob.data());
  double loss = 0.0;
  for (int64_t r = 0; r < rows.rows; ++r) loss += rows.coef[static_cast<size_t>(r)] * log_prob[r];
  const float* base = cavia ? context : theta;
  adapted.resize(grad.size());
  const auto step = static_cast<float>(lr);
  for (size_t k = 0; k < grad.size(); ++k) adapted[k] = base[k] - step * grad[k];
  return loss;
}

MetaObjective::MetaObjective(MlpEngine& engine, const PolicyHead& head,
                             std::span<const float> theta, std::vector<TaskPass>& tasks,
                             const MetaObjectiveOptions& options)
    : engine_(engine),
      head_(head),
      tasks_(tasks),
      options_(options),
      context_dim_(engine.layout().spec().context_dim) {
  Reset(theta);
}

void MetaObjective::Reset(std::span<const float> theta) {
  NEUROMOD_CHECK(static_cast<int64_t>(theta.size()) == engine_.layout().size(),
                 "meta-objective: theta does not match the layout");
  theta_.assign(theta.begin(), theta.end());
  jacobians_ready_ = false;
  hessian_products_ = 0;
  const auto& tasks = tasks_;
  const auto& options = options_;
  explicit_ = false;
  if (cavia()) {
    // Forming the Jacobians costs ~context_dim forward-over-reverse passes; applying the operator
    // costs two per product (cg_iterations + 1 products) and one for the gradient.
    const double bytes = 4.0 * static_cast<double>(tasks.size()) *
                         static_cast<double>(context_dim_) * static_cast<double>(theta.size());
    const bool cheaper = context_dim_ < 2 * (options.cg_iterations + 1) + 1;
    explicit_ = options.hvp == HvpMode::kExact &&
                (options.mixed_term == MixedTerm::kExplicit ||
                 (options.mixed_term == MixedTerm::kAuto && cheaper && bytes <= 256e6));
  }
}

void MetaObjective::BuildJacobians() {
  if (jacobians_ready_) return;
  jacobians_ready_ = true;
  const auto alpha = static_cast<float>(options_.fast_lr);
  const size_t p = theta_.size();
  jacobians_.resize(tasks_.size());
  std::vector<float> direction(static_cast<size_t>(context_dim_));
  for (size_t i = 0; i < tasks_.size(); ++i) {
    const TaskPass& t = tasks_[i];
    std::vector<float>& jac = jacobians_[i];
    jac.assign(static_cast<size_t>(context_dim_) * p, 0.0f);
    dd_out_.resize(static_cast<size_t>(t.pre_rows.rows * engine_.layout().out_dim()));
    for (int64_t k = 0; k < context_dim_; ++k) {
      // Row k: ∂φ'_k/∂θ = −α ∂²L_in/∂θ∂φ_k = −α D_{e_k} ∇_θ L_in.
      std::fill(direction.begin(), direction.end(), 0.0f);
      direction[static_cast<size_t>(k)] = -alpha;
      float* row = jac.data() + static_cast<size_t>(k) * p;
      engine_.TangentForward(theta_.data(), t.pre_act, nullptr, direction.data(), tan_);
      head_.LogProbGradientTangent(t.pre_act.out.data(), tan_.out.data(), t.pre_rows.actions.data(),
                                   t.pre_rows.coef.data(), t.pre_rows.rows, theta_.data(), nullptr,
                                   dd_out_.data(), row);
      engine_.TangentBackward(theta_.data(), t.pre_act, tan_, dd_out_.data(), nullptr,
                              direction.data(), row, nullptr);
    }
  }
}

const float* MetaObjective::PostTheta(size_t i) const {
  return cavia() ? theta_.data() : tasks_[i].adapted.data();
}

const float* MetaObjective::PostContext(size_t i) const {
  return cavia() ? tasks_[i].adapted.data() : nullptr;
}

void MetaObjective::AddInnerTranspose(const float* jacobian, const float* theta,
                                      const MlpActivations& act, const PackedRows& rows,
                                      const float* w, float* out) {
  const auto alpha = static_cast<float>(options_.fast_lr);
  if (jacobian != nullptr) {
    // (∂φ'/∂θ)ᵀ w with the task's Jacobian rows.
    const size_t p = theta_.size();
    for (int64_t k = 0; k < context_dim_; ++k) {
      const float wk = w[k];
      const float* row = jacobian + static_cast<size_t>(k) * p;
      for (size_t j = 0; j < p; ++j) out[j] += wk * row[j];
    }
    return;
  }
  dd_out_.resize(static_cast<size_t>(rows.rows * engine_.layout().out_dim()));
  if (cavia()) {
    dphi_.resize(static_cast<size_t>(context_dim_));
    for (int64_t k = 0; k < context_dim_; ++k) dphi_[static_cast<size_t>(k)] = -alpha * w[k];
    engine_.TangentForward(theta, act, nullptr, dphi_.data(), tan_);
    head_.LogProbGradientTangent(act.out.data(), tan_.out.data(), rows.actions.data(),
                                 rows.coef.data(), rows.rows, theta, nullptr, dd_out_.data(), out);
    engine_.TangentBackward(theta, act, tan_, dd_out_.data(), nullptr, dphi_.data(), out, nullptr);
    return;
  }
  pvec2_.resize(theta_.size());
  for (size_t k = 0; k < theta_.size(); ++k) pvec2_[k] = -alpha * w[k];
  engine_.TangentForward(theta, act, pvec2_.data(), nullptr, tan_);
  head_.LogProbGradientTangent(act.out.data(), tan_.out.data(), rows.actions.data(),
                               rows.coef.data(), rows.rows, theta, pvec2_.data(), dd_out_.data(),
                               out);
  engine_.TangentBackward(theta, act, tan_, dd_out_.data(), pvec2_.data(), nullptr, out, nullptr);
}

const float* MetaObjective::Jacobian(size_t task) const {
  return explicit_ ? jacobians_[task].data() : nullptr;
}

double MetaObjective::LossAndGradient(std::span<float> gradient) {
  if (explicit_) BuildJacobians();
  std::fill(gradient.begin(), gradient.end(), 0.0f);
  const float* theta = theta_.data();
  double loss = 0.0;
  for (size_t i = 0; i < tasks_.size(); ++i) {
    TaskPass& t = tasks_[i];
    PackedRows& rows = t.post_rows;
    engine_.Forward(PostTheta(i), PostContext(i), rows.obs.data(), rows.rows, t.post_act);
    head_.LogProb(t.post_act.out.data(), rows.actions.data(), rows.rows, PostTheta(i),
                  rows.old_log_prob.data());
    for (int64_t r = 0; r < rows.rows; ++r) loss += rows.coef[static_cast<size_t>(r)];  // ratio 1
    d_out_.resize(static_cast<size_t>(rows.rows * engine_.layout().out_dim()));
    if (cavia()) {
      u_.assign(static_cast<size_t>(context_dim_), 0.0f);
      head_.LogProbGradient(t.post_act.out.data(), rows.actions.data(), rows.coef.data(), rows.rows,
                            theta, d_out_.data(), gradient.data());
      engine_.Backward(theta, t.post_act, d_out_.data(), gradient.data(), u_.data(), false);
      AddInnerTranspose(Jacobian(i), theta, t.pre_act, t.pre_rows, u_.data(), gradient.data());
    } else {
      pvec_.assign(theta_.size(), 0.0f);
      head_.LogProbGradient(t.post_act.out.data(), rows.actions.data(), rows.coef.data(), rows.rows,
                            PostTheta(i), d_out_.data(), pvec_.data());
      engine_.Backward(PostTheta(i), t.post_act, d_out_.data(), pvec_.data(), nullptr, false);
      for (size_t k = 0; k < theta_.size(); ++k) gradient[k] += pvec_[k];
      AddInnerTranspose(nullptr, theta, t.pre_act, t.pre_rows, pvec_.data(), gradient.data());
    }
  }
  return loss;
}

void MetaObjective::ExactProduct(std::span<const float> v, std::span<float> out) {
  const float* theta = theta_.data();
  const auto alpha = static_cast<float>(options_.fast_lr);
  const int64_t out_dim = engine_.layout().out_dim();
  for (size_t i = 0; i < tasks_.size(); ++i) {
    TaskPass& t = tasks_[i];
    const PackedRows& pre = t.pre_rows;
    const PackedRows& post = t.post_rows;
    dd_out_.resize(static_cast<size_t>(pre.rows * out_dim));
    d_out_.resize(static_cast<size_t>(post.rows * out_dim));
    // The adapted point's tangent: dφ' = −α D_v ∇_φ L_in (CAVIA), dθ' = v − α D_v ∇_θ L_in (MAML).
    if (cavia()) {
      dphi_.resize(static_cast<size_t>(context_dim_));
      if (explicit_) {
        const float* jac = Jacobian(i);
        for (int64_t k = 0; k < context_dim_; ++k) {
          dphi_[static_cast<size_t>(k)] =
              static_cast<float>(rl::Dot({jac + static_cast<size_t>(k) * v.size(), v.size()}, v));
        }
      } else {
        engine_.TangentForward(theta, t.pre_act, v.data(), nullptr, tan_);
        head_.LogProbGradientTangent(t.pre_act.out.data(), tan_.out.data(), pre.actions.data(),
                                     pre.coef.data(), pre.rows, theta, v.data(), dd_out_.data(),
                                     nullptr);
        engine_.TangentBackward(theta, t.pre_act, tan_, dd_out_.data(), v.data(), nullptr, nullptr,
                                dphi_.data());
        for (float& d : dphi_) d *= -alpha;
      }
      engine_.TangentForward(theta, t.post_act, v.data(), dphi_.data(), tan_);
      head_.KlFisherProduct(t.post_act.out.data(), tan_.out.data(), post.kappa.data(), post.rows,
                            theta, v.data(), d_out_.data(), out.data());
      u_.assign(static_cast<size_t>(context_dim_), 0.0f);
      engine_.Backward(theta, t.post_act, d_out_.data(), out.data(), u_.data(), false);
      AddInnerTranspose(Jacobian(i), theta, t.pre_act, pre, u_.data(), out.data());
      continue;
    }
    engine_.TangentForward(theta, t.pre_act, v.data(), nullptr, tan_);
    pvec_.assign(theta_.size(), 0.0f);
    head_.LogProbGradientTangent(t.pre_act.out.data(), tan_.out.data(), pre.actions.data(),
                                 pre.coef.data(), pre.rows, theta, v.data(), dd_out_.data(),
                                 pvec_.data());
    engine_.TangentBackward(theta, t.pre_act, tan_, dd_out_.data(), v.data(), nullptr, pvec_.data(),
                            nullptr);
    for (size_t k = 0; k < theta_.size(); ++k) pvec_[k] = v[k] - alpha * pvec_[k];
    const float* adapted = PostTheta(i);
    engine_.TangentForward(adapted, t.post_act, pvec_.data(), nullptr, tan_);
    adapted_scratch_.assign(theta_.size(), 0.0f);
    head_.KlFisherProduct(t.post_act.out.data(), tan_.out.data(), post.kappa.data(), post.rows,
                          adapted, pvec_.data(), d_out_.data(), adapted_scratch_.data());
    engine_.Backward(adapted, t.post_act, d_out_.data(), adapted_scratch_.data(), nullptr, false);
    for (size_t k = 0; k < theta_.size(); ++k) out[k] += adapted_scratch_[k];
    AddInnerTranspose(nullptr, theta, t.pre_act, pre, adapted_scratch_.data(), out.data());
  }
}

void MetaObjective::KlGradient(const float* theta, float* out) {
  std::fill(out, out + theta_.size(), 0.0f);
  std::vector<float>& adapted = fd_adapted_;
  for (size_t i = 0; i < tasks_.size(); ++i) {
    TaskPass& t = tasks_[i];
    const PackedRows& post = t.post_rows;
    InnerStep(engine_, head_, theta, cavia() ? t.context.data() : nullptr, t.pre_rows,
              options_.algorithm, options_.fast_lr, pre_scratch_, adapted, inner_);
    const float* post_theta = cavia() ? theta : adapted.data();
    engine_.Forward(post_theta, cavia() ? adapted.data() : nullptr, post.obs.data(), post.rows,
                    post_scratch_);
    d_out_.resize(static_cast<size_t>(post.rows * engine_.layout().out_dim()));
    if (cavia()) {
      head_.KlGradient(post_scratch_.out.data(), t.post_act.out.data(), post.kappa.data(),
                       post.rows, theta, theta_.data(), d_out_.data(), out);
      u_.assign(static_cast<size_t>(context_dim_), 0.0f);
      engine_.Backward(theta, post_scratch_, d_out_.data(), out, u_.data(), false);
      AddInnerTranspose(nullptr, theta, pre_scratch_, t.pre_rows, u_.data(), out);
    } else {
      pvec_.assign(theta_.size(), 0.0f);
      head_.KlGradient(post_scratch_.out.data(), t.post_act.out.data(), post.kappa.data(),
                       post.rows, post_theta, PostTheta(i), d_out_.data(), pvec_.data());
      engine_.Backward(post_theta, post_scratch_, d_out_.data(), pvec_.data(), nullptr, false);
      for (size_t k = 0; k < theta_.size(); ++k) out[k] += pvec_[k];
      AddInnerTranspose(nullptr, theta, pre_scratch_, t.pre_rows, pvec_.data(), out);
    }
  }
}

void MetaObjective::KlHessianVectorProduct(std::span<const float> v, std::span<float> out) {
  ++hessian_products_;
  std::fill(out.begin(), out.end(), 0.0f);
  if (options_.hvp == HvpMode::kExact) {
    ExactProduct(v, out);
    return;
  }
  double norm = 0.0;
  for (float x : theta_) norm += static_cast<double>(x) * x;
  const double eps = options_.finite_difference_eps / (std::sqrt(norm) + 1e-8);
  const size_t n = theta_.size();
  fd_theta_.resize(n);
  fd_plus_.resize(n);
  fd_minus_.resize(n);
  for (size_t k = 0; k < n; ++k) fd_theta_[k] = static_cast<float>(theta_[k] + eps * v[k]);
  KlGradient(fd_theta_.data(), fd_plus_.data());
  for (size_t k = 0; k < n; ++k) fd_theta_[k] = static_cast<float>(theta_[k] - eps * v[k]);
  KlGradient(fd_theta_.data(), fd_minus_.data());
  for (size_t k = 0; k < n; ++k) {
    out[k] = static_cast<float>((static_cast<double>(fd_plus_[k]) - fd_minus_[k]) / (2.0 * eps));
  }
}

rl::TrpoEvaluation MetaObjective::Evaluate(std::span<const float> theta) {
  rl::TrpoEvaluation e;
  for (size_t i = 0; i < tasks_.size(); ++i) {
    TaskPass& t = tasks_[i];
    const PackedRows& post = t.post_rows;
    InnerStep(engine_, head_, theta.data(), cavia() ? t.context.data() : nullptr, t.pre_rows,
              options_.algorithm, options_.fast_lr, pre_scratch_, adapted_scratch_, inner_,
              /*keep_deltas=*/false);
    const float* post_theta = cavia() ? theta.data() : adapted_scratch_.data();
    engine_.Forward(post_theta, cavia() ? adapted_scratch_.data() : nullptr, post.obs.data(),
                    post.rows, post_scratch_);
    log_prob_.resize(static_cast<size_t>(post.rows));
    head_.LogProb(post_scratch_.out.data(), post.actions.data(), post.rows, post_theta,
                  log_prob_.data());
    for (int64_t r = 0; r < post.rows; ++r) {
      const auto k = static_cast<size_t>(r);
      e.loss += post.coef[k] * std::exp(log_prob_[k] - post.old_log_prob[k]);
    }
    e.kl += head_.Kl(post_scratch_.out.data(), t.post_act.out.data(), post.kappa.data(), post.rows,
                     post_theta, PostTheta(i));
  }
  return e;
}

}  // namespace neuromod::metarl
