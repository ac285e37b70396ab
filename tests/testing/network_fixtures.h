// Shared fixtures of the fast-path tests: a small plain actor-critic (6 inputs = 4 observation
// values + a 2-task label, trunk 5-4, 3 actions) built identically for the hand-differentiated and
// the autograd path, and PPO samples whose ratios spread across the clip range.
#ifndef NEUROMOD_TESTS_TESTING_NETWORK_FIXTURES_H_
#define NEUROMOD_TESTS_TESTING_NETWORK_FIXTURES_H_

#include <ATen/CPUGeneratorImpl.h>

#include <memory>

#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/networks.h"
#include "neuromod/rl/ppo/ppo.h"

namespace neuromod::testing {

constexpr int64_t kPlainInput = 6, kPlainActions = 3;

// The same initial parameters for either path; biases are moved off their zero initialisation so
// that the bias terms are exercised.
inline std::shared_ptr<rl::CategoricalActorCriticNetImpl> PlainNet(bool manual, int heads) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(11);
  auto net = std::make_shared<rl::CategoricalActorCriticNetImpl>(
      rl::ActorCriticNetOptions(kPlainInput, kPlainActions)
          .hidden_sizes({5, 4})
          .num_heads(heads)
          .head_init_scale(1.0)
          .manual_gradients(manual),
      gen);
  torch::NoGradGuard no_grad;
  auto noise = at::make_generator<at::CPUGeneratorImpl>(5);
  for (auto& item : net->named_parameters()) {
    if (item.key().find("bias") != std::string::npos) item.value().normal_(0.0, 0.3, noise);
  }
  return net;
}

// `rows` samples; old log-probabilities are the network's own (selected head) shifted by up to
// ±0.5, so that ratios fall inside and outside the clip range.
inline rl::PpoSamples PlainSamples(rl::ActorCriticImpl& net, int64_t rows, uint64_t seed) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  rl::PpoSamples s;
  s.states = torch::rand({rows, kPlainInput}, gen);
  s.actions = torch::randint(0, kPlainActions, {rows}, gen, torch::kLong);
  s.returns = torch::randn({rows}, gen);
  s.advantages = torch::randn({rows}, gen);
  torch::NoGradGuard no_grad;
  const auto logp = torch::log_softmax(net.Forward(s.states).logits, -1)
                        .gather(1, s.actions.unsqueeze(1))
                        .squeeze(1);
  s.old_log_probs = (logp + (torch::rand({rows}, gen) - 0.5)).contiguous();
  return s;
}

inline double MaxAbsDifference(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

}  // namespace neuromod::testing

#endif  // NEUROMOD_TESTS_TESTING_NETWORK_FIXTURES_H_
