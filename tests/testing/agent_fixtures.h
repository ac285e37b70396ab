// Shared fixtures of the agent tests: a two-task bandit context, agents built by method name,
// parameter snapshots and a training loop on the bandit environments of rl/ppo.
#ifndef NEUROMOD_TESTS_TESTING_AGENT_FIXTURES_H_
#define NEUROMOD_TESTS_TESTING_AGENT_FIXTURES_H_

#include <memory>
#include <string>
#include <vector>

#include "neuromod/agents/ppo_agent.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/ppo/bandit_test_env.h"

namespace neuromod::testing {

inline lifelong::AgentContext Context(int tasks = 2, uint64_t seed = 7) {
  lifelong::AgentContext c;
  c.observation_space = env::Space::Box({4}, env::DType::kUInt8, 0, 255);
  c.action_space = env::Space::Discrete(3);
  c.num_tasks = tasks;
  c.label_dim = tasks;
  c.seed = seed;
  c.threads = 1;
  return c;
}

inline std::unique_ptr<lifelong::Agent> Make(const std::string& method,
                                             Json config = Json::object(), uint64_t seed = 7) {
  return lifelong::MethodRegistry::Global().Get(method, "method").factory(config, Context(2, seed));
}

inline std::vector<torch::Tensor> Params(lifelong::Agent& agent) {
  std::vector<torch::Tensor> out;
  for (auto& p : dynamic_cast<agents::PpoAgent&>(agent).network().parameters())
    out.push_back(p.detach().clone());
  return out;
}

inline bool Same(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!torch::equal(a[i], b[i])) return false;
  }
  return true;
}

inline void Train(lifelong::Agent& agent, int task, int iterations, int paying) {
  auto envs = MakeBandits(paying);
  for (int i = 0; i < iterations; ++i) agent.TrainIteration(*envs);
  (void)task;
}

}  // namespace neuromod::testing

#endif  // NEUROMOD_TESTS_TESTING_AGENT_FIXTURES_H_
