#include "neuromod/rl/recurrent/recurrent_ppo.h"

#include <torch/nn/utils/clip_grad.h>

#include <cmath>

#include "neuromod/rl/advantages.h"

namespace neuromod::rl {

RecurrentRollout::RecurrentRollout(int64_t steps, int64_t streams, int64_t input_size,
                                   int64_t hidden_size)
    : inputs(torch::zeros({steps, streams, input_size})),
      starts(torch::zeros({steps, streams})),
      actions(torch::zeros({steps, streams}, torch::kInt64)),
      log_probs(torch::zeros({steps, streams})),
      values(torch::zeros({steps + 1, streams})),
      rewards(torch::zeros({steps, streams})),
      continues(torch::ones({steps, streams})),
      initial_hidden(torch::zeros({streams, hidden_size})) {}

RecurrentTargets ComputeRecurrentTargets(const RecurrentRollout& rollout,
                                         const RecurrentPpoOptions& options) {
  const int64_t t = rollout.steps(), n = rollout.streams();
  RecurrentTargets out{torch::zeros({t, n}), torch::zeros({t, n})};
  const torch::Tensor rewards = rollout.rewards.contiguous();
  const torch::Tensor continues = rollout.continues.contiguous();
  const torch::Tensor values = rollout.values.contiguous();
  AdvantageInputs in;
  in.steps = t;
  in.columns = n;
  in.rewards = rewards.data_ptr<float>();
  in.continues = continues.data_ptr<float>();
  in.values = values.data_ptr<float>();
  AdvantageOptions ao;
  ao.gamma = options.gamma;
  ao.tau = options.gae_lambda;
  ComputeReturnsAndAdvantages(in, ao, out.returns.data_ptr<float>(),
                              out.advantages.data_ptr<float>());
  const torch::Tensor a = out.advantages;
  const double std = t * n > 1 ? a.std().item<double>() : 0.0;
  out.advantages = (a - a.mean()) / (std + 1e-8);
  return out;
}

PpoLossValues RecurrentPpoLossAndBackward(GruActorCriticImpl& net, const RecurrentRollout& rollout,
                                          const RecurrentTargets& targets,
                                          const torch::Tensor& columns,
                                          const RecurrentPpoOptions& options) {
  const auto pick = [&](const torch::Tensor& x) { return x.index_select(1, columns); };
  const RecurrentOutput out = net.Unroll(
      pick(rollout.inputs), rollout.initial_hidden.index_select(0, columns), pick(rollout.starts));
  const int64_t rows = out.values.numel();
  const int64_t num_actions = out.logits.size(-1);
  const torch::Tensor logits = out.logits.reshape({rows, num_actions});
  const torch::Tensor values = out.values.reshape({rows});
  const torch::Tensor l = logits.detach().contiguous(), v = values.detach().contiguous();
  const torch::Tensor actions = pick(rollout.actions).reshape({rows}).contiguous();
  const torch::Tensor old = pick(rollout.log_probs).reshape({rows}).contiguous();
  const torch::Tensor ret = pick(targets.returns).reshape({rows}).contiguous();
  const torch::Tensor adv = pick(targets.advantages).reshape({rows}).contiguous();
  torch::Tensor grad_logits = torch::empty_like(l), grad_values = torch::empty_like(v);
  PpoOptions loss_options;
  loss_options.ppo_ratio_clip = options.clip;
  loss_options.entropy_weight = options.entropy_weight;
  loss_options.value_loss_weight = options.value_loss_weight;
  const PpoLossValues f = PpoLossAndGradient(
      l.data_ptr<float>(), v.data_ptr<float>(), actions.data_ptr<int64_t>(), old.data_ptr<float>(),
      ret.data_ptr<float>(), adv.data_ptr<float>(), rows, num_actions, loss_options,
      grad_logits.data_ptr<float>(), grad_values.data_ptr<float>());
  if (std::isfinite(f.total)) {
    torch::autograd::backward({logits, values}, {grad_logits, grad_values});
  }
  return f;
}

RecurrentPpo::RecurrentPpo(GruActorCritic net, const RecurrentPpoOptions& options,
                           at::Generator generator)
    : net_(std::move(net)),
      options_(options),
      generator_(std::move(generator)),
      optimizer_(net_->parameters(),
                 torch::optim::AdamOptions(options.learning_rate).eps(options.adam_eps)) {}

RecurrentPpoStats RecurrentPpo::Update(const RecurrentRollout& rollout) {
  const RecurrentTargets targets = ComputeRecurrentTargets(rollout, options_);
  const int64_t n = rollout.streams();
  const int64_t groups = std::min<int64_t>(options_.minibatches, n);
  RecurrentPpoStats stats;
  int updates = 0;
  for (int epoch = 0; epoch < options_.epochs; ++epoch) {
    const torch::Tensor order = torch::randperm(n, generator_, torch::kInt64);
    for (int64_t g = 0; g < groups; ++g) {
      const int64_t begin = g * n / groups, end = (g + 1) * n / groups;
      optimizer_.zero_grad();
      const PpoLossValues f = RecurrentPpoLossAndBackward(*net_, rollout, targets,
                                                          order.slice(0, begin, end), options_);
      if (!std::isfinite(f.total)) continue;
      const double norm =
          torch::nn::utils::clip_grad_norm_(net_->parameters(), options_.gradient_clip);
      optimizer_.step();
      stats.policy_loss += f.policy;
      stats.value_loss += f.value;
      stats.entropy += f.entropy;
      stats.grad_norm += norm;
      ++updates;
    }
  }
  if (updates > 0) {
    stats.policy_loss /= updates;
    stats.value_loss /= updates;
    stats.entropy /= updates;
    stats.grad_norm /= updates;
  }
  return stats;
}

}  // namespace neuromod::rl
