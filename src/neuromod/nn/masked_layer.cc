#include "neuromod/nn/masked_layer.h"

#include <cmath>
#include <string>
#include <vector>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::nn {

namespace {

// S_eff = c_t·S_t + Σ_{j<t} c_j·P_j with c = softmax(β[t, 0..t]) and the detached previous scores
// P ([t, numel]), as one autograd node with a hand-written backward: g_j = <∂L/∂S_eff, P_j>,
// g_t = <∂L/∂S_eff, S_t>, ∂L/∂β[t, j] = c_j (g_j − Σ_k c_k g_k), ∂L/∂S_t = c_t ∂L/∂S_eff. The
// generic graph (select/narrow/softmax on β, a [1, t] × [t, numel] product, a broadcast product)
// cost several times more, mostly in the degenerate-shape GEMM of its backward and in tiny ops.
class CombineScoresFunction : public torch::autograd::Function<CombineScoresFunction> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& beta,
                               const torch::Tensor& own, const torch::Tensor& previous,
                               int64_t task) {
    const torch::Tensor row = beta[task].narrow(0, 0, task + 1).to(torch::kDouble).contiguous();
    const torch::Tensor c = torch::softmax(row, 0).to(torch::kFloat);
    ctx->save_for_backward({c, own, previous});
    ctx->saved_data["task"] = task;
    ctx->saved_data["num_tasks"] = beta.size(0);
    const float* cp = c.data_ptr<float>();
    torch::Tensor out = own.mul(static_cast<double>(cp[task]));
    torch::Tensor flat = out.view({-1});
    for (int64_t j = 0; j < task; ++j) flat.add_(previous[j], static_cast<double>(cp[j]));
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const float* c = saved[0].data_ptr<float>();
    const torch::Tensor& own = saved[1];
    const torch::Tensor& previous = saved[2];
    const int64_t t = ctx->saved_data["task"].toInt();
    const int64_t num_tasks = ctx->saved_data["num_tasks"].toInt();
    const torch::Tensor g = grads[0].contiguous();
    const torch::Tensor gflat = g.view({-1});
    std::vector<double> gc(static_cast<size_t>(t) + 1);
    for (int64_t j = 0; j < t; ++j)
      gc[static_cast<size_t>(j)] = torch::dot(gflat, previous[j]).item<double>();
    gc[static_cast<size_t>(t)] = torch::dot(gflat, own.reshape({-1})).item<double>();
    double mean = 0.0;
    for (int64_t j = 0; j <= t; ++j) mean += c[j] * gc[static_cast<size_t>(j)];
    torch::Tensor grad_beta = torch::zeros({num_tasks, num_tasks});
    float* gb = grad_beta.data_ptr<float>() + t * num_tasks;
    for (int64_t j = 0; j <= t; ++j)
      gb[j] = static_cast<float>(c[j] * (gc[static_cast<size_t>(j)] - mean));
    return {grad_beta, g.mul(static_cast<double>(c[t])), torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

MaskedLayer::MaskedLayer(std::vector<int64_t> weight_shape, int64_t fan_in,
                         const MaskedLayerOptions& options, at::Generator generator)
    : options_(options), fan_in_(fan_in) {
  NEUROMOD_CHECK(options.num_tasks() >= 1, "a masked layer needs at least one task");
  NEUROMOD_CHECK(fan_in > 0, "fan_in must be positive");
  torch::NoGradGuard no_grad;
  const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
  const double constant = std::sqrt(2.0) / std::sqrt(static_cast<double>(fan_in));
  torch::Tensor w0 = torch::empty(weight_shape).uniform_(-bound, bound, generator);
  weight_ = register_parameter("weight", w0.sign().mul_(constant), /*requires_grad=*/false);
  for (int t = 0; t < options.num_tasks(); ++t) {
    torch::Tensor s = torch::empty(weight_shape).uniform_(-bound, bound, generator);
    scores_.push_back(register_parameter("scores_" + std::to_string(t), s));
  }
  if (options.combination() != MaskCombination::kRandom) {
    beta_ = register_parameter("beta", torch::zeros({options.num_tasks(), options.num_tasks()}));
  }
  // A buffer, so that module save/load carries it: after a reload, tasks already learned must be
  // evaluated with their own consolidated scores, not through the combination.
  tasks_learned_ = register_buffer("tasks_learned", torch::zeros({1}, torch::kLong));
}

void MaskedLayer::SetTask(int task, bool new_task) {
  NEUROMOD_CHECK(task >= 0 && task < options_.num_tasks(), "task ", task, " out of range [0, ",
                 options_.num_tasks(), ")");
  task_ = task;
  SyncTasksLearned();
  if (new_task && options_.combination() != MaskCombination::kRandom && task > 0) {
    torch::NoGradGuard no_grad;
    const std::vector<double> init = InitialCoefficients(options_.combination(), task);
    for (int j = 0; j <= task; ++j) beta_[task][j].fill_(init[static_cast<size_t>(j)]);
  }
}

bool MaskedLayer::UsesCombination() const {
  return options_.combination() != MaskCombination::kRandom && task_ > 0 &&
         task_ >= num_tasks_learned_;
}

void MaskedLayer::RefreshPrevious() {
  bool stale = previous_task_ != task_ || !previous_.defined();
  if (!stale) {
    for (int j = 0; j < task_; ++j) {
      if (scores_[static_cast<size_t>(j)]._version() !=
          previous_versions_[static_cast<size_t>(j)]) {
        stale = true;
        break;
      }
    }
  }
  if (!stale) return;
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> rows;
  previous_versions_.assign(static_cast<size_t>(task_), 0);
  for (int j = 0; j < task_; ++j) {
    rows.push_back(scores_[static_cast<size_t>(j)].detach().reshape({-1}));
    previous_versions_[static_cast<size_t>(j)] = scores_[static_cast<size_t>(j)]._version();
  }
  previous_ = torch::stack(rows);  // [t, numel], a copy
  previous_task_ = task_;
  cached_task_ = -1;
}

const torch::Tensor& MaskedLayer::PreviousScores() {
  NEUROMOD_CHECK(UsesCombination(), "previous scores exist only while combining masks");
  RefreshPrevious();
  return previous_;
}

torch::Tensor MaskedLayer::EffectiveScores() {
  const torch::Tensor& own = scores_[static_cast<size_t>(task_)];
  if (!UsesCombination()) return own;
  RefreshPrevious();
  return CombineScoresFunction::apply(beta_, own, previous_, static_cast<int64_t>(task_));
}

torch::Tensor MaskedLayer::EffectiveWeight() {
  if (torch::GradMode::is_enabled()) {
    return MaskedWeight(EffectiveScores(), weight_, options_.mask_type(),
                        options_.strict_threshold());
  }
  const bool combination = UsesCombination();
  if (combination) RefreshPrevious();
  const int64_t score_version = scores_[static_cast<size_t>(task_)]._version();
  const int64_t beta_version = combination ? beta_._version() : -1;
  if (cached_task_ == task_ && cached_score_version_ == score_version &&
      cached_beta_version_ == beta_version && cached_combination_ == combination &&
      cached_weight_.defined()) {
    return cached_weight_;
  }
  cached_weight_ =
      MaskedWeight(EffectiveScores(), weight_, options_.mask_type(), options_.strict_threshold());
  cached_task_ = task_;
  cached_score_version_ = score_version;
  cached_beta_version_ = beta_version;
  cached_combination_ = combination;
  return cached_weight_;
}

void MaskedLayer::EndTask() {
  if (UsesCombination()) {
    torch::NoGradGuard no_grad;
    const torch::Tensor consolidated = EffectiveScores().clone();
    scores_[static_cast<size_t>(task_)].copy_(consolidated);
  }
  num_tasks_learned_ = std::max(num_tasks_learned_, task_ + 1);
  tasks_learned_.fill_(static_cast<int64_t>(num_tasks_learned_));
  cached_task_ = -1;
}

void MaskedLayer::SyncTasksLearned() {
  const auto learned = tasks_learned_.item<int64_t>();
  NEUROMOD_CHECK(learned >= 0 && learned <= options_.num_tasks(), "a masked layer records ",
                 learned, " learned tasks of ", options_.num_tasks());
  if (learned != num_tasks_learned_) {
    num_tasks_learned_ = static_cast<int>(learned);
    cached_task_ = -1;
    previous_task_ = -1;
  }
}

torch::Tensor MaskedLayer::Mask(int task) const {
  NEUROMOD_CHECK(task >= 0 && task < options_.num_tasks(), "task out of range");
  return ThresholdMask(scores_[static_cast<size_t>(task)], options_.mask_type(),
                       options_.strict_threshold());
}

std::vector<double> MaskedLayer::Coefficients(int task) const {
  if (options_.combination() == MaskCombination::kRandom || task == 0) return {1.0};
  torch::NoGradGuard no_grad;
  const torch::Tensor c = torch::softmax(beta_[task].narrow(0, 0, task + 1).to(torch::kDouble), 0);
  return std::vector<double>(c.data_ptr<double>(), c.data_ptr<double>() + task + 1);
}

std::vector<torch::Tensor> MaskedLayer::CurrentTrainableParameters() const {
  std::vector<torch::Tensor> out{scores_[static_cast<size_t>(task_)]};
  if (options_.combination() != MaskCombination::kRandom && beta_.defined()) out.push_back(beta_);
  return out;
}

}  // namespace neuromod::nn
