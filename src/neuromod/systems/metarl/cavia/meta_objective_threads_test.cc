// The meta-update split over compute threads (meta_objective.h: fixed task lanes summed in lane
// order) gives the same bits for 1, 2 and 3 threads: whole CAVIA/MAML iterations on CT-graph
// (aggregated rows) and 2D navigation (dense rows), NPN with hard and soft gates.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "neuromod/core/config_io.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/registry.h"
#include "neuromod/systems/metarl/cavia/meta_trainer.h"

namespace neuromod::metarl {
namespace {
namespace meta_objective_threads_test {

struct Case {
  std::string name;
  bool navigation;
  MetaAlgorithm algorithm;
  nn::NMGate gate;
};

EnvironmentFactory Factory(bool navigation) {
  if (navigation) {
    return [] { return env::MakeEnvironment("nav2d", Json{{"max_episode_steps", 15}}); };
  }
  const Json config =
      LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/ctgraph/metarl_d2.yaml");
  return [config] { return env::MakeEnvironment("ctgraph", config); };
}

std::vector<float> Train(const Case& c, int threads, int iterations) {
  MlpSpec spec;
  spec.obs_dim = c.navigation ? 2 : 17;
  spec.context_dim = c.algorithm == MetaAlgorithm::kCavia ? 3 : 0;
  spec.hidden = {10, 8};
  spec.nm_size = 3;
  spec.gate = c.gate;
  spec.head = c.navigation ? HeadKind::kGaussian : HeadKind::kCategorical;
  spec.action_dim = c.navigation ? 2 : 3;
  const MlpLayout layout(spec);
  std::vector<float> theta(static_cast<size_t>(layout.size()));
  Rng rng(3);
  for (float& x : theta) x = static_cast<float>(0.3 * rng.Normal());
  MetaTrainerOptions options;
  options.meta_batch = 7;  // lanes of 1 and 2 tasks
  options.batch = 5;
  options.objective.algorithm = c.algorithm;
  options.objective.fast_lr = c.algorithm == MetaAlgorithm::kCavia ? 0.5 : 0.1;
  options.objective.threads = threads;
  MetaTrainer trainer(layout, theta, Factory(c.navigation), options, 31);
  for (int i = 0; i < iterations; ++i) trainer.Iterate(i);
  return {trainer.theta().begin(), trainer.theta().end()};
}

class MetaObjectiveThreads : public ::testing::TestWithParam<Case> {};

TEST_P(MetaObjectiveThreads, IterationsAreBitIdenticalForAnyThreadCount) {
  const std::vector<float> one = Train(GetParam(), 1, 3);
  for (int threads : {2, 3}) {
    const std::vector<float> other = Train(GetParam(), threads, 3);
    ASSERT_EQ(one.size(), other.size());
    EXPECT_EQ(std::memcmp(one.data(), other.data(), one.size() * sizeof(float)), 0)
        << threads << " threads";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Settings, MetaObjectiveThreads,
    ::testing::Values(Case{"ct_cavia_hard", false, MetaAlgorithm::kCavia, nn::NMGate::kHard},
                      Case{"ct_maml_soft", false, MetaAlgorithm::kMaml, nn::NMGate::kSoft},
                      Case{"nav_cavia_soft", true, MetaAlgorithm::kCavia, nn::NMGate::kSoft}),
    [](const auto& info) { return info.param.name; });

}  // namespace meta_objective_threads_test
}  // namespace
}  // namespace neuromod::metarl
