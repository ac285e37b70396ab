#include "neuromod/rl/recurrent/gru_actor_critic.h"

#include <cmath>

namespace neuromod::rl {

GruActorCriticImpl::GruActorCriticImpl(const GruActorCriticOptions& options,
                                       at::Generator generator)
    : options_(options) {
  gru = register_module("gru", torch::nn::GRUCell(torch::nn::GRUCellOptions(
                                   options.input_size(), options.hidden_size())));
  policy =
      register_module("policy", torch::nn::Linear(options.hidden_size(), options.num_actions()));
  value = register_module("value", torch::nn::Linear(options.hidden_size(), 1));
  torch::NoGradGuard no_grad;
  const double gru_bound = 1.0 / std::sqrt(static_cast<double>(options.hidden_size()));
  for (auto& p : gru->parameters()) p.uniform_(-gru_bound, gru_bound, generator);
  const double head_bound = 1.0 / std::sqrt(static_cast<double>(options.hidden_size()));
  for (auto* head : {&policy, &value}) {
    (*head)->weight.uniform_(-head_bound, head_bound, generator);
    (*head)->bias.uniform_(-head_bound, head_bound, generator);
  }
  policy->weight.mul_(options.policy_init_scale());
}

RecurrentOutput GruActorCriticImpl::Step(const torch::Tensor& x, const torch::Tensor& h) {
  torch::Tensor next = gru->forward(x, h);
  return {policy->forward(next), value->forward(next).squeeze(-1), next};
}

RecurrentOutput GruActorCriticImpl::Unroll(const torch::Tensor& x, const torch::Tensor& h0,
                                           const torch::Tensor& starts) {
  const int64_t steps = x.size(0);
  const torch::Tensor keep = (1.0f - starts).unsqueeze(-1);  // [T, N, 1]
  std::vector<torch::Tensor> hidden;
  hidden.reserve(static_cast<size_t>(steps));
  torch::Tensor h = h0;
  for (int64_t t = 0; t < steps; ++t) {
    h = gru->forward(x[t], h * keep[t]);
    hidden.push_back(h);
  }
  const torch::Tensor all = torch::stack(hidden);  // [T, N, H]
  return {policy->forward(all), value->forward(all).squeeze(-1), h};
}

torch::Tensor GruActorCriticImpl::InitialHidden(int64_t n) const {
  return torch::zeros({n, options_.hidden_size()});
}

}  // namespace neuromod::rl
