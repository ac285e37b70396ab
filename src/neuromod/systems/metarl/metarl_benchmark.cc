// One CAVIA meta-training iteration at the reference settings of `metarl-nav2d` and
// `metarl-ct-d2` (Table 4.1 / nm-metarl's train_*.sh: 20 tasks × 20 trajectories, context 5,
// hidden 100 resp. 200 × 2, NM 4 resp. 8, hard gate), with the per-phase split as counters
// (seconds per iteration): sampling (pre and post, batched inference and environment steps),
// baseline fit (with GAE and packing), inner step, TRPO gradient, Hessian products + CG, line
// search. `BM_MatmulFloor` replays the exact GEMM shapes of one iteration (recorded from the
// engine) on bare BLAS: the floor the engine's arithmetic cannot beat. One thread (intra-op and
// OpenBLAS), as a run uses. The policy is trained a few iterations first so that trajectories
// and line searches are representative rather than those of the initial policy.
#include <ATen/CPUGeneratorImpl.h>
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>

#include "neuromod/core/config_io.h"
#include "neuromod/env/registry.h"
#include "neuromod/nn/blas.h"
#include "neuromod/nn/runtime.h"
#include "neuromod/systems/metarl/meta_trainer.h"
#include "neuromod/systems/metarl/mlp_engine_internal.h"
#include "neuromod/systems/metarl/policy.h"

namespace neuromod::metarl {
namespace {

const bool kSingleThread = [] {
  nn::SetTorchThreads(1);
  return true;
}();

struct Setting {
  EnvironmentFactory make_env;
  MlpSpec spec;
};

Setting MakeSetting(bool navigation, bool neuromodulated) {
  Setting s;
  s.spec.context_dim = 5;
  s.spec.nm_size = neuromodulated ? (navigation ? 4 : 8) : 0;
  if (navigation) {
    s.make_env = [] { return env::MakeEnvironment("nav2d", Json::object()); };
    s.spec.obs_dim = 2;
    s.spec.hidden = {100, 100};
    s.spec.head = HeadKind::kGaussian;
    s.spec.action_dim = 2;
  } else {
    // configs/envs/ctgraph/metarl_d2.yaml (nm-metarl's ctgraph.json).
    const Json config = ParseYaml(R"(
general_seed: 2
graph_shape: {depth: 2, branching_factor: 2, wait_prob: 0.0}
reward: {high_reward_value: 1.0, crash_reward_value: -0.01, reward_distribution: needle_in_haystack}
observations: {MDP_decision_s: true, MDP_wait_s: true, wait_states: [2, 8], decision_states: [9, 11],
               graph_ends: [12, 15]}
image_dataset: {seed: 1, nr_of_images: 16, noise_on_images_on_read: 0, small_rotation_on_read: 1}
observation: onehot
)");
    s.make_env = [config] { return env::MakeEnvironment("ctgraph", config); };
    s.spec.obs_dim = 17;
    s.spec.hidden = {200, 200};
    s.spec.head = HeadKind::kCategorical;
    s.spec.action_dim = 3;
  }
  return s;
}

std::unique_ptr<MetaTrainer> MakeTrainer(const Setting& s, int warmup) {
  MetaPolicy policy(s.spec, at::make_generator<at::CPUGeneratorImpl>(42));
  std::vector<float> theta(static_cast<size_t>(policy->num_parameters()));
  policy->CopyParametersTo(theta.data());
  MetaTrainerOptions options;  // 20 tasks × 20 trajectories, fast lr 0.5, TRPO defaults
  auto trainer = std::make_unique<MetaTrainer>(MlpLayout(s.spec), theta, s.make_env, options, 42);
  for (int i = 0; i < warmup; ++i) trainer->Iterate(i);
  return trainer;
}

// state.range(0): 1 navigation, 0 CT-graph d2; range(1): 1 NPN, 0 SPN.
void BM_CaviaIteration(benchmark::State& state) {
  (void)kSingleThread;
  const Setting s = MakeSetting(state.range(0) == 1, state.range(1) == 1);
  auto trainer = MakeTrainer(s, 5);
  int64_t it = 5;
  double sampling = 0, baseline = 0, inner = 0, gradient = 0, cg = 0, line = 0, steps = 0,
         tries = 0;
  for (auto _ : state) {
    const IterationStats st = trainer->Iterate(it++);
    sampling += st.sampling_seconds;
    baseline += st.baseline_seconds;
    inner += st.inner_seconds;
    gradient += st.trpo.gradient_seconds;
    cg += st.trpo.cg_seconds;
    line += st.trpo.line_search_seconds;
    steps += static_cast<double>(st.env_steps);
    tries += st.trpo.line_search_tries;
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["sampling_s"] = sampling / n;
  state.counters["baseline_s"] = baseline / n;
  state.counters["inner_s"] = inner / n;
  state.counters["gradient_s"] = gradient / n;
  state.counters["hvp_cg_s"] = cg / n;
  state.counters["line_search_s"] = line / n;
  state.counters["ls_tries"] = tries / n;
  state.counters["env_steps"] = steps / n;
}
BENCHMARK(BM_CaviaIteration)
    ->ArgsProduct({{1, 0}, {1, 0}})
    ->ArgNames({"nav", "npn"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_MatmulFloor(benchmark::State& state) {
  (void)kSingleThread;
  const Setting s = MakeSetting(state.range(0) == 1, state.range(1) == 1);
  auto trainer = MakeTrainer(s, 5);
  engine_internal::GemmShapeRecorder recorder;
  engine_internal::GemmShapeRecorder::active = &recorder;
  trainer->Iterate(5);
  engine_internal::GemmShapeRecorder::active = nullptr;
  int64_t largest = 0;
  double macs = 0;
  for (const auto& g : recorder.shapes) {
    largest = std::max({largest, g.m * g.k, g.k * g.n, g.m * g.n});
    macs += static_cast<double>(g.m) * g.n * g.k;
  }
  std::vector<float> a(static_cast<size_t>(largest), 0.5f), b(a), c(a);
  for (auto _ : state) {
    for (const auto& g : recorder.shapes) {
      const int64_t lda = g.trans_a ? g.m : g.k, ldb = g.trans_b ? g.k : g.n;
      nn::blas::Gemm(g.trans_a, g.trans_b, g.m, g.n, g.k, 1.0f, a.data(), lda, b.data(), ldb, 0.0f,
                     c.data(), g.n);
    }
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["gemms"] = static_cast<double>(recorder.shapes.size());
  state.counters["gflop"] = 2.0 * macs * 1e-9;
  state.counters["gflop_per_s"] = benchmark::Counter(
      2.0 * macs, benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
}
BENCHMARK(BM_MatmulFloor)
    ->ArgsProduct({{1, 0}, {1, 0}})
    ->ArgNames({"nav", "npn"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace neuromod::metarl
