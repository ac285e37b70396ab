#include "neuromod/agents/ewc_agent.h"

#include <string>

#include "neuromod/core/error.h"
#include "neuromod/nn/kernels.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::agents {

EwcAgent::EwcAgent(const EwcMethodOptions& options, bool multi_head,
                   const lifelong::AgentContext& context)
    : PpoAgent(options.ppo, context), options_(options) {
  const rl::ObservationEncoder encoder(context.observation_space, context.label_dim);
  Init(std::make_shared<rl::CategoricalActorCriticNetImpl>(
      rl::ActorCriticNetOptions(encoder.encoded_dim(), context.num_actions())
          .hidden_sizes(options.ppo.hidden_sizes)
          .num_heads(multi_head ? std::max(context.num_tasks, 1) : 1),
      generator()));
}

void EwcAgent::AfterUpdate(const rl::PpoSamples& samples) { rollouts_.push_back(samples); }

torch::Tensor EwcFisher(rl::ActorCriticImpl& network, rl::FlatRmsprop& optimizer,
                        const std::vector<rl::PpoSamples>& rollouts, const rl::PpoOptions& options,
                        at::Generator& generator) {
  torch::Tensor fisher_task = torch::zeros_like(optimizer.flat_params());
  float* fisher = fisher_task.data_ptr<float>();
  const int64_t num_params = fisher_task.numel();
  rl::PpoMinibatchGradient gradient;
  for (const rl::PpoSamples& stored : rollouts) {
    rl::PpoSamples data = stored;
    data.advantages = rl::NormalizeAdvantages(stored.advantages);
    const int64_t n = data.size();
    const int64_t batch = std::max<int64_t>(1, n / options.num_mini_batches);
    const rl::PpoSamples shuffled =
        data.IndexSelect(torch::randperm(n, generator, torch::TensorOptions().dtype(torch::kLong)));
    const float scale = static_cast<float>(1.0 / static_cast<double>(batch));
    for (int64_t begin = 0; begin < n; begin += batch) {
      const int64_t length = std::min(batch, n - begin);
      optimizer.ZeroGrad();
      gradient(network, shuffled, begin, length, options);
      nn::kernels::AccumulateScaledSquares(optimizer.flat_grad().data_ptr<float>(), scale, fisher,
                                           num_params);
    }
  }
  optimizer.ZeroGrad();
  return fisher_task;
}

double EwcPenalty(const torch::Tensor& params, const torch::Tensor& anchor,
                  const torch::Tensor& fisher, double lambda, torch::Tensor& grad) {
  const int64_t n = params.numel();
  NEUROMOD_CHECK(anchor.numel() == n && fisher.numel() == n && grad.numel() == n,
                 "EWC penalty: parameter, anchor, Fisher and gradient sizes differ");
  NEUROMOD_CHECK(params.is_contiguous() && anchor.is_contiguous() && fisher.is_contiguous() &&
                     grad.is_contiguous(),
                 "EWC penalty: tensors must be contiguous");
  torch::NoGradGuard no_grad;
  return lambda * nn::kernels::QuadraticPenalty(
                      params.data_ptr<float>(), anchor.data_ptr<float>(), fisher.data_ptr<float>(),
                      static_cast<float>(2.0 * lambda), grad.data_ptr<float>(), n);
}

torch::Tensor OnlineFisher(const torch::Tensor& fisher, const torch::Tensor& fisher_task,
                           double alpha) {
  torch::NoGradGuard no_grad;
  const torch::Tensor previous = fisher.defined() ? fisher : torch::zeros_like(fisher_task);
  return alpha * previous + (1.0 - alpha) * fisher_task;
}

torch::Tensor EwcAgent::EstimateFisher() {
  return EwcFisher(network(), ppo().optimizer(), rollouts_, ppo().options(), generator());
}

void EwcAgent::BeforeEndTask() {
  const torch::Tensor fisher_task = EstimateFisher();
  torch::NoGradGuard no_grad;
  if (!fisher_task.isfinite().all().item<bool>()) {
    throw RuntimeFailure("EWC Fisher information of the task is not finite");
  }
  fisher_ = OnlineFisher(fisher_, fisher_task, options_.ewc_alpha);
  anchor_ = ppo().optimizer().flat_params().clone();
  rollouts_.clear();
}

rl::Ppo::Penalty EwcAgent::MakePenalty() {
  if (!fisher_.defined()) return {};
  const double lambda = options_.ewc_lambda;
  return [this, lambda](const torch::Tensor& params, torch::Tensor& grad) -> double {
    return EwcPenalty(params, anchor_, fisher_, lambda, grad);
  };
}

void EwcAgent::SaveExtra(torch::serialize::OutputArchive& archive) const {
  archive.write("has_fisher", torch::tensor({static_cast<int64_t>(fisher_.defined())}), true);
  if (fisher_.defined()) {
    archive.write("fisher", fisher_, true);
    archive.write("anchor", anchor_, true);
  }
  archive.write("num_rollouts", torch::tensor({static_cast<int64_t>(rollouts_.size())}), true);
  for (size_t i = 0; i < rollouts_.size(); ++i) {
    const std::string k = "rollout_" + std::to_string(i) + "_";
    archive.write(k + "states", rollouts_[i].states, true);
    archive.write(k + "actions", rollouts_[i].actions, true);
    archive.write(k + "log_probs", rollouts_[i].old_log_probs, true);
    archive.write(k + "returns", rollouts_[i].returns, true);
    archive.write(k + "advantages", rollouts_[i].advantages, true);
  }
}

void EwcAgent::LoadExtra(torch::serialize::InputArchive& archive) {
  torch::Tensor flag, count;
  archive.read("has_fisher", flag, true);
  fisher_ = torch::Tensor();
  anchor_ = torch::Tensor();
  if (flag.item<int64_t>() != 0) {
    archive.read("fisher", fisher_, true);
    archive.read("anchor", anchor_, true);
    const auto& params = ppo().optimizer().flat_params();
    if (fisher_.sizes() != params.sizes() || anchor_.sizes() != params.sizes() ||
        fisher_.scalar_type() != params.scalar_type() ||
        anchor_.scalar_type() != params.scalar_type()) {
      throw RuntimeFailure(internal::Concat(
          "EWC state: the Fisher diagonal and anchor hold ", fisher_.numel(), " and ",
          anchor_.numel(), " values; the network has ", params.numel(), " parameters"));
    }
  }
  archive.read("num_rollouts", count, true);
  rollouts_.clear();
  if (count.numel() != 1 || count.item<int64_t>() < 0 || count.item<int64_t>() > (1 << 20)) {
    throw RuntimeFailure("EWC state: 'num_rollouts' is malformed");
  }
  for (int64_t i = 0; i < count.item<int64_t>(); ++i) {
    const std::string k = "rollout_" + std::to_string(i) + "_";
    rl::PpoSamples s;
    archive.read(k + "states", s.states, true);
    archive.read(k + "actions", s.actions, true);
    archive.read(k + "log_probs", s.old_log_probs, true);
    archive.read(k + "returns", s.returns, true);
    archive.read(k + "advantages", s.advantages, true);
    rollouts_.push_back(s);
  }
}

}  // namespace neuromod::agents
