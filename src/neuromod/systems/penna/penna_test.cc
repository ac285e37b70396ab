#include "neuromod/systems/penna/penna.h"

#include <gtest/gtest.h>

#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/envs/ctgraph/ctgraph.h"
#include "neuromod/envs/tmaze/tmaze.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::systems::penna {
namespace {
namespace penna_test {

Json EnvConfig(const std::string& file) {
  return LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/" + file);
}

PennaOptions ShortCtGraph(int threads) {
  PennaOptions o = CtGraphPreset(2, EnvConfig("ctgraph/penna_d2.yaml"));
  o.evolution.ga.population = 30;
  o.evolution.generations = 4;
  o.evolution.schedule.trials = 2;
  o.evolution.schedule.episodes = 40;  // switch in [5, 35]
  o.autoencoder.epochs = 2;
  o.threads = threads;
  return o;
}

std::vector<evolution::GenerationStats> RunAll(const PennaOptions& o) {
  evolution::Communicator single;
  PennaRun run(o, single);
  std::vector<evolution::GenerationStats> stats;
  while (!run.done()) stats.push_back(run.RunGeneration());
  return stats;
}

TEST(Penna, ShortCtGraphRunIsSaneAndIndependentOfThreads) {
  const auto one = RunAll(ShortCtGraph(1));
  const auto two = RunAll(ShortCtGraph(2));
  ASSERT_EQ(one.size(), 4u);
  for (size_t g = 0; g < one.size(); ++g) {
    EXPECT_EQ(one[g].generation, static_cast<int>(g));
    EXPECT_EQ(one[g].best, two[g].best);
    EXPECT_EQ(one[g].mean, two[g].mean);
    EXPECT_EQ(one[g].worst, two[g].worst);
    EXPECT_EQ(one[g].steps, two[g].steps);
    EXPECT_EQ(one[g].episodes, 30 * 2 * 40);
    EXPECT_LE(one[g].worst, one[g].mean);
    EXPECT_LE(one[g].mean, one[g].best);
    EXPECT_GE(one[g].worst, -0.4 * 40);  // a crash in every episode at worst
    // 40 episodes, 4 leaves, one switch: 40 − 4 + 0.5 when both searches fit.
    EXPECT_DOUBLE_EQ(one[g].optimal, 36.5);
    // The optimum is an expectation (a lucky search can beat it), but the episode after the
    // switch always misses: at most 39 per trial.
    EXPECT_LE(one[g].best, 39.0);
  }
}

TEST(Penna, ElitismKeepsTheBestGenome) {
  PennaOptions o = ShortCtGraph(1);
  evolution::Communicator single;
  PennaRun run(o, single);
  run.RunGeneration();
  const evolution::Genome best = run.evolution().best_genome();
  const auto& next = run.evolution().population();
  EXPECT_NE(std::find(next.begin(), next.end(), best), next.end());
}

// The state a checkpoint needs: the evolution's (generation, population, best, buffer) and the
// autoencoder's (weights, optimiser state). Restored into a fresh run, the next generations
// are bit-identical to the uninterrupted run's.
TEST(Penna, RestoredStateContinuesBitIdentically) {
  PennaOptions o = ShortCtGraph(2);
  evolution::Communicator single;
  PennaRun original(o, single);
  original.RunGeneration();
  original.RunGeneration();
  const auto state = original.evolution().GetState();
  std::stringstream weights;
  original.autoencoder().Save(weights);
  PennaRun resumed(o, single);
  resumed.evolution().SetState(state);
  resumed.autoencoder().Load(weights);
  while (!original.done()) {
    const auto a = original.RunGeneration();
    const auto b = resumed.RunGeneration();
    EXPECT_EQ(a.generation, b.generation);
    EXPECT_EQ(a.best, b.best);
    EXPECT_EQ(a.mean, b.mean);
    EXPECT_EQ(a.steps, b.steps);
  }
  EXPECT_TRUE(resumed.done());
  EXPECT_EQ(original.evolution().population(), resumed.evolution().population());
}

TEST(Penna, ShortTMazeRunWithTheConvAutoencoder) {
  PennaOptions o = TMazePreset(EnvConfig("tmaze/penna.yaml"));
  o.evolution.ga.population = 10;
  o.evolution.generations = 2;
  o.evolution.schedule.trials = 2;
  o.evolution.schedule.episodes = 36;  // seg 12, m 5: switches [7, 17], [19, 29]
  o.autoencoder.epochs = 1;
  o.autoencoder.batches_per_epoch = 4;
  const auto stats = RunAll(o);
  ASSERT_EQ(stats.size(), 2u);
  EXPECT_EQ(stats[1].episodes, 10 * 2 * 36);
  EXPECT_GE(stats[1].worst, -0.4 * 36);
  EXPECT_LE(stats[1].best, 36.0 - 2.0);  // two switches, each followed by a miss
}

TEST(Penna, ShippedEnvironmentConfigsAreTheReferenceOnes) {
  for (int depth : {2, 3}) {
    const std::string file = "ctgraph/penna_d" + std::to_string(depth) + ".yaml";
    EXPECT_EQ(envs::ctgraph::CTGraphSchema().ToJson(
                  envs::ctgraph::CTGraphSchema().Parse(EnvConfig(file))),
              envs::ctgraph::CTGraphSchema().ToJson(
                  envs::ctgraph::CTGraphSchema().Parse(CtGraphEnvConfig(depth))))
        << file;
  }
  EXPECT_EQ(envs::tmaze::TMazeSchema().ToJson(
                envs::tmaze::TMazeSchema().Parse(EnvConfig("tmaze/penna.yaml"))),
            envs::tmaze::TMazeSchema().ToJson(envs::tmaze::TMazeSchema().Parse(TMazeEnvConfig())));
}

TEST(Penna, BadOptionsAreUsageErrors) {
  evolution::Communicator single;
  PennaOptions o = ShortCtGraph(1);
  o.evolution.ga.population = 4;  // below a segment of 5
  EXPECT_THROW(PennaRun(o, single), UsageError);
  o = ShortCtGraph(1);
  o.evolution.generations = -1;
  EXPECT_THROW(PennaRun(o, single), UsageError);
  o = ShortCtGraph(1);
  o.evolution.schedule.num_goals = 8;  // depth 2 has 4 leaves
  EXPECT_THROW(PennaRun(o, single), UsageError);
}

}  // namespace penna_test
}  // namespace
}  // namespace neuromod::systems::penna
