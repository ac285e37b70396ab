// Half-Cheetah stepping cost: one environment step = 5 MuJoCo physics steps (frame skip 5) plus
// the observation and reward, with random actions inside [-1, 1], resetting every 200 steps
// (thesis §4.6's environment; target ≥ 20,000 steps/s per core).
#include <benchmark/benchmark.h>

#include "neuromod/core/rng.h"
#include "neuromod/envs/mujoco/half_cheetah.h"

namespace neuromod::envs::mujoco {
namespace {

void BM_HalfCheetahStep(benchmark::State& state) {
  HalfCheetahEnv env(CheetahTask::kVelocity, CheetahOptions{});
  std::vector<float> obs(20);
  std::vector<float> actions(6 * 4096);
  Rng rng(1);
  for (auto& a : actions) a = static_cast<float>(rng.Uniform(-1.0, 1.0));
  env.Reset(0, env::AsBytes(obs));
  size_t i = 0;
  for (auto _ : state) {
    const std::span<const float> a(actions.data() + 6 * (i++ & 4095), 6);
    if (env.Step(env::Action::Continuous(a), env::AsBytes(obs)).done()) {
      env.Reset(env::AsBytes(obs));
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HalfCheetahStep);

}  // namespace
}  // namespace neuromod::envs::mujoco
