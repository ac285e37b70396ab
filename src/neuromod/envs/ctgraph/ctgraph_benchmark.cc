// CT-graph stepping throughput: single instances (image and one-hot observations, optimal and
// uniformly random action patterns, resets included) and VectorEnv batches of 4 and 64 copies.
// Run: neuromod_benchmarks --benchmark_filter=CTGraph
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "neuromod/core/rng.h"
#include "neuromod/env/vector_env.h"
#include "neuromod/envs/ctgraph/ctgraph.h"

namespace neuromod::envs::ctgraph {
namespace {

constexpr size_t kRandomActions = 4096;  // power of two

CTGraphOptions BenchOptions(const std::string& observation) {
  CTGraphOptions o;  // CT8 (d3_imgseed1_pomdp_wait)
  o.observation = observation;
  o.goal = 5;
  return o;
}

std::vector<int64_t> RandomActions(int64_t num_actions) {
  Rng rng(1);
  std::vector<int64_t> actions(kRandomActions);
  for (auto& a : actions) a = static_cast<int64_t>(rng.Below(static_cast<uint64_t>(num_actions)));
  return actions;
}

void BM_CTGraphStep(benchmark::State& state, const std::string& observation, bool optimal) {
  CTGraph env(BenchOptions(observation));
  std::vector<uint8_t> obs(env.observation_space().bytes());
  const auto bytes = env::AsBytes(obs);
  const std::vector<int64_t> actions =
      optimal ? env.OptimalActions(env.goal()) : RandomActions(env.action_space().n);
  env.Reset(0, bytes);
  size_t t = 0;
  double total_reward = 0;
  for (auto _ : state) {
    const auto result = env.Step(env::Action::Discrete(actions[t]), bytes);
    total_reward += result.reward;
    benchmark::DoNotOptimize(obs.data());
    if (optimal) {
      ++t;
    } else {
      t = (t + 1) & (kRandomActions - 1);
    }
    if (result.done()) {
      env.Reset(bytes);
      if (optimal) t = 0;
    }
  }
  benchmark::DoNotOptimize(total_reward);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_CTGraphStep, image_optimal, std::string("image"), true);
BENCHMARK_CAPTURE(BM_CTGraphStep, image_random, std::string("image"), false);
BENCHMARK_CAPTURE(BM_CTGraphStep, onehot_optimal, std::string("onehot"), true);
BENCHMARK_CAPTURE(BM_CTGraphStep, onehot_random, std::string("onehot"), false);

// N copies following the optimal action sequence (VectorEnv auto-resets them).
void BM_CTGraphVectorEnv(benchmark::State& state) {
  const auto n = static_cast<size_t>(state.range(0));
  std::vector<std::unique_ptr<env::Environment>> copies;
  for (size_t i = 0; i < n; ++i) copies.push_back(std::make_unique<CTGraph>(BenchOptions("image")));
  const auto optimal = static_cast<const CTGraph&>(*copies[0]).OptimalActions(5);
  env::VectorEnv vec(std::move(copies));
  vec.Reset(0);
  std::vector<size_t> phase(n, 0);
  std::vector<int64_t> actions(n);
  for (auto _ : state) {
    for (size_t i = 0; i < n; ++i) actions[i] = optimal[phase[i]];
    vec.Step(actions);
    const auto terminated = vec.terminated();
    const auto truncated = vec.truncated();
    for (size_t i = 0; i < n; ++i) {
      phase[i] = (terminated[i] != 0 || truncated[i] != 0) ? 0 : phase[i] + 1;
    }
    benchmark::DoNotOptimize(vec.observations().data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(n));
}
BENCHMARK(BM_CTGraphVectorEnv)->Arg(4)->Arg(64);

}  // namespace
}  // namespace neuromod::envs::ctgraph
