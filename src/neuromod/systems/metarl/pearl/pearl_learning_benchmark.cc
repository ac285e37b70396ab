// A learning sanity check of the PEARL implementation, not a reproduction: PEARL on the point
// robot with narrower networks and fewer gradient steps than Table 4.3 (so that it runs in
// minutes on one core), reporting oyster's deterministic test metric (the final trajectory's
// return after two exploration trajectories, averaged over the 40 goals) before and after
// training. Run with --benchmark_filter=PearlPointRobotLearning; one repetition.
#include <benchmark/benchmark.h>

#include "neuromod/nn/libtorch.h"
#include "neuromod/nn/runtime.h"
#include "neuromod/systems/metarl/pearl/pearl_algorithm.h"

namespace neuromod::metarl {
namespace {

void BM_PearlPointRobotLearning(benchmark::State& state) {
  torch::set_num_threads(1);
  nn::SetBlasThreads(1);
  PearlOptions o = PearlPreset("point-robot");
  o.net_size = 64;
  o.encoder_size = 64;
  o.meta_batch = 8;
  o.batch_size = 128;
  o.num_train_steps_per_itr = 250;
  const int64_t iterations = state.range(0);
  if (state.range(1) > 0) {  // fewer goals (1: plain SAC on one fixed goal)
    o.env_config = Json{{"num_tasks", state.range(1)}};
    o.num_train_tasks = o.num_eval_tasks = state.range(1);
  }
  for (auto _ : state) {
    PearlAlgorithm pearl(o, 0);
    const double before = pearl.EvaluateTasks(pearl.eval_tasks());
    PearlIterationStats last;
    for (int64_t i = 0; i < iterations; ++i) last = pearl.RunIteration();
    state.counters["last_qf_loss"] = last.last_losses.qf_loss;
    state.counters["last_kl_div"] = last.last_losses.kl_div;
    state.counters["last_z_variance"] = last.last_losses.z_variance;
    state.counters["last_z_mean_abs"] = last.last_losses.z_mean_abs;
    state.counters["test_return_before"] = before;
    state.counters["test_return_after"] = pearl.EvaluateTasks(pearl.eval_tasks());
    const PearlMetaTestResult test = pearl.MetaTest(pearl.eval_tasks(), 5);
    for (size_t n = 0; n < test.mean_per_trajectory.size(); ++n) {
      state.counters["metatest_traj" + std::to_string(n)] = test.mean_per_trajectory[n];
    }
  }
}
BENCHMARK(BM_PearlPointRobotLearning)
    ->Args({60, 0})
    ->Args({8, 1})
    ->Args({8, 0})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
}  // namespace neuromod::metarl
