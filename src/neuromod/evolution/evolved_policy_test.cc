#include "neuromod/evolution/evolved_policy.h"

#include <gtest/gtest.h>

#include <istream>
#include <ostream>

#include "neuromod/core/config_io.h"
#include "neuromod/envs/ctgraph/ctgraph.h"
#include "neuromod/evolution/evaluate.h"
#include "neuromod/evolution/schedule.h"

namespace neuromod::evolution {
namespace {
namespace evolved_policy_test {

// A fixed feature extractor: latent k = mean of pixels 9k..9k+8 of a 12×12 image, / 254.
class BlockMeans : public FeatureExtractor {
 public:
  int latent_size() const override { return 16; }
  void Encode(std::span<const uint8_t> obs, int n, std::span<float> latents) override {
    for (int r = 0; r < n; ++r) {
      for (int k = 0; k < 16; ++k) {
        float sum = 0;
        for (int p = 0; p < 9; ++p) sum += obs[static_cast<size_t>(r * 144 + 9 * k + p)];
        latents[static_cast<size_t>(r * 16 + k)] = sum / (9 * 254.0f);
      }
    }
  }
  double Train(const ObservationBuffer&, const PixelLookup&, Rng&) override { return 0.0; }
  void Save(std::ostream&) const override {}
  void Load(std::istream&) override {}
};

// Without noise the policy acting on the CT-graph collects exactly the reward the fitness
// evaluation computes from the precomputed input table.
TEST(EvolvedPolicy, MatchesTheFitnessEvaluationWithoutNoise) {
  const Json config =
      LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/ctgraph/penna_d2.yaml");
  BlockMeans extractor;
  auto task = MakeTaskEnvironment("ctgraph", config);
  InputTable inputs{16, std::vector<float>(static_cast<size_t>(16 * task->num_observations()))};
  for (int id = 0; id < task->num_observations(); ++id) {
    std::vector<float> z(16);
    extractor.Encode(task->observation(id), 1, z);
    LatentToInput(z, std::span<float>(inputs.values).subspan(static_cast<size_t>(16 * id), 16));
  }
  const Trial trial{{1, 2}, {20}};
  int nontrivial = 0;
  for (uint64_t seed = 0; seed < 30; ++seed) {
    Rng rng(seed);
    const Genome genome = RandomInitialGenome(16, 1, 3, 3, 3.0, rng);
    Network net;
    EvaluationOptions no_noise{5, 0.0f, 1000};
    const double expected =
        EvaluateIndividual(MakePhenotype(genome), *task, {trial}, 40, inputs, no_noise, 0, net)
            .fitness;
    envs::ctgraph::CTGraph env(envs::ctgraph::CTGraphSchema().Parse(config));
    EvolvedPolicy policy(genome, extractor, env.observation_space(), 5, 0.0f, 1);
    std::vector<std::byte> obs(env.observation_space().bytes());
    std::vector<int64_t> action(1);
    double total = 0;
    policy.ResetState(-1);
    for (int e = 0; e < 40; ++e) {
      env.SetGoal(e < 20 ? 1 : 2);
      env.Reset(0, obs);
      for (int step = 0; step < 100; ++step) {
        policy.Act(obs, 1, env::ActMode::kSample, {action, {}});
        const auto r = env.Step(env::Action::Discrete(action[0]), obs);
        total += r.reward;
        if (r.done()) break;
      }
    }
    EXPECT_NEAR(total, expected, 1e-9) << "seed " << seed;
    nontrivial += expected != -0.4 * 40;
  }
  EXPECT_GT(nontrivial, 0);
}

}  // namespace evolved_policy_test
}  // namespace
}  // namespace neuromod::evolution
