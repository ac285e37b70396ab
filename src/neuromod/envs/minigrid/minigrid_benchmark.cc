// Throughput of the native Minigrid Crossing environment (thesis §5.5.2 MG10 tasks):
// single-instance stepping including the 7×7×3 observation (cached per layout and pose), the
// uncached view computation alone (gather, occlusion, encode), and reset cost (layout generation +
// first view). Run: build-*/benchmarks/neuromod_benchmarks --benchmark_filter=Crossing
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

#include "neuromod/core/rng.h"
#include "neuromod/envs/minigrid/crossing.h"

namespace neuromod::minigrid {
namespace {

CrossingOptions Options(const char* name, int64_t layout_seed) {
  CrossingOptions o;
  o.name = name;
  o.num_actions = 3;
  o.fixed_layout_seed = layout_seed;
  return o;
}

// Random left/right/forward actions (pre-drawn), auto-reset on episode end. Arg 0/1: Gymnasium
// seeding (a new layout every episode); arg 2: an MG10 task (fixed layout seed 860).
void BM_CrossingStep(benchmark::State& state) {
  const char* name = state.range(0) == 0 ? "SimpleCrossingS9N3" : "LavaCrossingS9N2";
  CrossingEnv env(Options(name, state.range(0) == 2 ? 860 : -1));
  std::vector<uint8_t> obs(kViewEncodingSize);
  env.Reset(1, env::AsBytes(obs));
  Rng rng(3);
  std::vector<int64_t> actions(4096);
  for (auto& a : actions) a = static_cast<int64_t>(rng.Below(3));
  size_t t = 0;
  int64_t episodes = 0;
  for (auto _ : state) {
    const auto r = env.Step(env::Action::Discrete(actions[t++ & 4095]), env::AsBytes(obs));
    if (r.done()) {
      env.Reset(env::AsBytes(obs));
      ++episodes;
    }
    benchmark::DoNotOptimize(obs.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["episodes"] = static_cast<double>(episodes);
  state.SetLabel(std::string(name) + (state.range(0) == 2 ? " fixed_layout_seed=860" : ""));
}
BENCHMARK(BM_CrossingStep)->Arg(0)->Arg(1)->Arg(2);

void BM_CrossingAgentView(benchmark::State& state) {
  CrossingEnv env(Options("SimpleCrossingS9N3", 860));
  std::vector<uint8_t> obs(kViewEncodingSize);
  env.Reset(0, env::AsBytes(obs));
  const Grid& grid = env.grid();
  int k = 0;
  for (auto _ : state) {
    const int x = 1 + (k % 7);
    const int y = 1 + ((k / 7) % 7);
    grid.EncodeAgentView(x, y, k & 3, obs);
    benchmark::DoNotOptimize(obs.data());
    ++k;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CrossingAgentView);

// Reset: layout generation (Gymnasium mode: continue the stream) or rebuild of a fixed seed's
// layout (SeedSequence + PCG64 seeding each time), plus the first observation.
void BM_CrossingReset(benchmark::State& state) {
  const bool fixed = state.range(0) != 0;
  CrossingEnv env(Options("LavaCrossingS9N3", fixed ? 860 : -1));
  std::vector<uint8_t> obs(kViewEncodingSize);
  env.Reset(0, env::AsBytes(obs));
  for (auto _ : state) {
    env.Reset(env::AsBytes(obs));
    benchmark::DoNotOptimize(obs.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(fixed ? "fixed_layout_seed=860" : "stream");
}
BENCHMARK(BM_CrossingReset)->Arg(0)->Arg(1);

void BM_CrossingResetWithSeed(benchmark::State& state) {
  CrossingEnv env(Options("LavaCrossingS9N3", -1));
  std::vector<uint8_t> obs(kViewEncodingSize);
  uint64_t seed = 0;
  for (auto _ : state) {
    env.Reset(seed++, env::AsBytes(obs));
    benchmark::DoNotOptimize(obs.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CrossingResetWithSeed);

}  // namespace
}  // namespace neuromod::minigrid
