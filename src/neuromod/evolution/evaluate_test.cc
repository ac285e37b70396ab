#include "neuromod/evolution/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "neuromod/core/config_io.h"
#include "neuromod/evolution/features.h"
#include "neuromod/evolution/ga.h"

namespace neuromod::evolution {
namespace {
namespace evaluate_test {

Json PennaConfig(const std::string& file) {
  return LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/" + file);
}

TEST(LatentTransform, MaxNormalisedLogitClippedToUnitInterval) {
  // z = [0, .2, .5, .6, .8, 1]: 0 → 1e−5; divide by max + 1e−5 = 1.00001; logit:
  // 1e−5 → −11.5 → 0; 0.199998 → ln 0.25 → 0; 0.499995 → −2e−5 → 0;
  // 0.599994 → ln(1.49995) = 0.405432; 0.799992 → 1.386 → 1; 0.99999 → 11.5 → 1.
  const std::vector<float> z{0.0f, 0.2f, 0.5f, 0.6f, 0.8f, 1.0f};
  std::vector<float> x(z.size());
  LatentToInput(z, x);
  EXPECT_EQ(x[0], 0.0f);
  EXPECT_EQ(x[1], 0.0f);
  EXPECT_EQ(x[2], 0.0f);
  EXPECT_NEAR(x[3], 0.405432, 1e-5);
  EXPECT_EQ(x[4], 1.0f);
  EXPECT_EQ(x[5], 1.0f);
  // An all-zero latent: every z becomes 1e−5/(2e−5) = 0.5 → logit 0 → 0.
  const std::vector<float> zero(4, 0.0f);
  std::vector<float> y(4, 7.0f);
  LatentToInput(zero, y);
  for (float v : y) EXPECT_EQ(v, 0.0f);
}

TEST(ObservationBuffer, CircularAndSamplesDistinctSlots) {
  ObservationBuffer buffer(5);
  const std::vector<uint16_t> first{1, 2, 3};
  buffer.Push(first);
  EXPECT_EQ(buffer.size(), 3);
  const std::vector<uint16_t> second{4, 5, 6, 7};
  buffer.Push(second);  // wraps: slots [6, 7, 3, 4, 5]
  EXPECT_EQ(buffer.size(), 5);
  EXPECT_EQ(buffer.position(), 2);
  EXPECT_EQ(buffer.slots(), (std::vector<uint16_t>{6, 7, 3, 4, 5}));
  Rng rng(2);
  std::vector<uint16_t> ids;
  buffer.SampleIds(5, rng, ids);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<uint16_t>{3, 4, 5, 6, 7}));  // 5 distinct slots = all of them
  buffer.SampleIds(32, rng, ids);
  EXPECT_EQ(ids.size(), 5u);
}

TEST(TaskEnvironment, CtGraphIdsNameTheEmittedObservation) {
  for (const char* file : {"ctgraph/penna_d2.yaml", "ctgraph/penna_d3.yaml"}) {
    auto env = MakeTaskEnvironment("ctgraph", PennaConfig(file));
    Rng rng(4);
    for (int episode = 0; episode < 300; ++episode) {
      env->SetGoal(static_cast<int>(rng.Below(static_cast<uint64_t>(env->num_goals()))));
      int id = env->Reset();
      for (int step = 0; step < 20; ++step) {
        const auto expected = env->observation(id);
        ASSERT_EQ(0, std::memcmp(expected.data(), env->last_observation().data(), expected.size()))
            << file << " id " << id;
        // Mostly correct actions so that leaves are reached.
        const int64_t action =
            rng.Bernoulli(0.1)
                ? static_cast<int64_t>(rng.Below(3))
                : (env->state_name() == "decision" ? 1 + static_cast<int64_t>(rng.Below(2)) : 0);
        const TaskStep s = env->Step(action);
        if (s.done) break;
        id = s.observation;
      }
    }
  }
}

TEST(TaskEnvironment, TMazeIdsNameTheEmittedObservation) {
  auto env = MakeTaskEnvironment("tmaze", PennaConfig("tmaze/penna.yaml"));
  EXPECT_EQ(env->num_goals(), 4);
  Rng rng(8);
  for (int episode = 0; episode < 300; ++episode) {
    env->SetGoal(static_cast<int>(rng.Below(4)));
    int id = env->Reset();
    for (int step = 0; step < 50; ++step) {
      const auto expected = env->observation(id);
      ASSERT_EQ(0, std::memcmp(expected.data(), env->last_observation().data(), expected.size()));
      const TaskStep s = env->Step(rng.Bernoulli(0.7) ? 0 : static_cast<int64_t>(rng.Below(3)));
      if (s.done) break;
      id = s.observation;
    }
  }
}

// Constant policies on the penna CT-graph d2: a network without connections outputs only noise
// (|y| ≤ 0.001 → action 0): home → wait → decision → 0 crashes, −0.4 per episode.
TEST(Evaluate, ConstantPoliciesScoreAsHandComputed) {
  auto env = MakeTaskEnvironment("ctgraph", PennaConfig("ctgraph/penna_d2.yaml"));
  InputTable inputs{16,
                    std::vector<float>(static_cast<size_t>(16 * env->num_observations()), 0.5f)};
  const std::vector<Trial> schedule{{{0, 3}, {40}}, {{2, 1}, {60}}};
  Network net;
  std::vector<uint16_t> observed;
  const Phenotype silent = MakePhenotype(ZeroGenome(16, 1, 3, 3));
  const EvaluationResult r =
      EvaluateIndividual(silent, *env, schedule, 100, inputs, {}, 1, net, &observed);
  EXPECT_NEAR(r.fitness, -40.0, 1e-9);  // 100 crashes × −0.4 per trial, mean over 2 trials
  EXPECT_EQ(r.episodes, 200);
  EXPECT_EQ(r.steps, 600);  // home, wait, decision acted on in every episode
  ASSERT_EQ(observed.size(), 600u);
  EXPECT_EQ(observed[0], 0);      // home image 0, variant 0
  EXPECT_EQ(observed[1], 3 * 2);  // the wait image (2)
  EXPECT_EQ(observed[2], 3 * 3);  // the decision image (3)

  // The same on the T-maze (3 passes): always forward runs start → (1,3) → junction (2,3) →
  // wall: 3 observations acted on, −0.4 per episode, 50 episodes: −20 per trial.
  auto maze = MakeTaskEnvironment("tmaze", PennaConfig("tmaze/penna.yaml"));
  InputTable maze_inputs{
      8, std::vector<float>(static_cast<size_t>(8 * maze->num_observations()), 0.0f)};
  const Phenotype forward = MakePhenotype(ZeroGenome(8, 1, 2, 2));
  const EvaluationResult m = EvaluateIndividual(forward, *maze, {{{0, 1, 2}, {16, 33}}}, 50,
                                                maze_inputs, {3, 0.001f, 100}, 2, net);
  EXPECT_NEAR(m.fitness, -20.0, 1e-9);
  EXPECT_EQ(m.steps, 150);
}

TEST(Evaluate, DeterministicForASeedAndDifferentAcrossSeeds) {
  auto env = MakeTaskEnvironment("ctgraph", PennaConfig("ctgraph/penna_d2.yaml"));
  Rng rng(12);
  InputTable inputs{16, {}};
  for (int i = 0; i < 16 * env->num_observations(); ++i) {
    inputs.values.push_back(static_cast<float>(rng.Uniform()));
  }
  const std::vector<Trial> schedule{{{1, 2}, {50}}};
  Network a, b;
  int differs = 0;
  for (int k = 0; k < 20; ++k) {
    Rng grng(static_cast<uint64_t>(k));
    const Phenotype p = MakePhenotype(RandomInitialGenome(16, 1, 3, 3, 2.0, grng));
    const double x = EvaluateIndividual(p, *env, schedule, 100, inputs, {}, 5, a).fitness;
    const double y = EvaluateIndividual(p, *env, schedule, 100, inputs, {}, 5, b).fitness;
    EXPECT_EQ(x, y);
    differs += x != -40.0;
  }
  EXPECT_GT(differs, 0);  // random dense networks do more than crash at the first decision
}

}  // namespace evaluate_test
}  // namespace
}  // namespace neuromod::evolution
