// One CAVIA meta-training iteration at the reference settings of `metarl-nav2d`,
// `metarl-ct-d2/d3/d4` and `metarl-cheetah-dir` (nm-metarl's train_*.sh, docs/metarl.md: e.g. nav2d
// 20 tasks × 20 trajectories, context 5, hidden 100 × 2, NM 4, hard gate), with the per-phase split
// as counters (seconds per iteration): sampling (pre and post, batched inference and environment
// steps), baseline fit (with GAE and packing), inner step, TRPO gradient, Hessian products + CG,
// line search. `BM_MatmulFloor` replays the exact GEMM shapes of one iteration (recorded from the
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
#include "neuromod/systems/metarl/cavia/meta_tester.h"
#include "neuromod/systems/metarl/cavia/meta_trainer.h"
#include "neuromod/systems/metarl/cavia/policy.h"
#include "neuromod/systems/metarl/engine/mlp_engine_internal.h"

namespace neuromod::metarl {
namespace {

const bool kSingleThread = [] {
  nn::SetTorchThreads(1);
  return true;
}();

struct Setting {
  EnvironmentFactory make_env;
  MlpSpec spec;
  int64_t meta_batch = 20, batch = 20, test_batch = 40;
  double fast_lr = 0.5;
};

constexpr int kCheetah = 4;
bool CheetahBuilt() { return env::EnvironmentRegistry::Global().Contains("cheetah-dir"); }

// The reference settings (nm-metarl's train_*.sh): 0 2D navigation, 1–3 CT-graph depth 2–4,
// 4 Half-Cheetah direction (MuJoCo builds only).
Setting MakeSetting(int which, bool neuromodulated) {
  Setting s;
  if (which == kCheetah) {  // metarl-cheetah-dir: context 50, 200 × 2, NM 32, soft gate, lr 10
    s.make_env = [] { return env::MakeEnvironment("cheetah-dir", Json::object()); };
    s.spec.obs_dim = 20;
    s.spec.context_dim = 50;
    s.spec.hidden = {200, 200};
    s.spec.nm_size = neuromodulated ? 32 : 0;
    s.spec.gate = nn::NMGate::kSoft;
    s.spec.head = HeadKind::kGaussian;
    s.spec.action_dim = 6;
    s.meta_batch = 40;
    s.fast_lr = 10.0;
    return s;
  }
  if (which == 0) {
    s.make_env = [] { return env::MakeEnvironment("nav2d", Json::object()); };
    s.spec.obs_dim = 2;
    s.spec.context_dim = 5;
    s.spec.hidden = {100, 100};
    s.spec.nm_size = neuromodulated ? 4 : 0;
    s.spec.head = HeadKind::kGaussian;
    s.spec.action_dim = 2;
    return s;
  }
  // configs/envs/ctgraph/metarl_d{2,3,4}.yaml (nm-metarl's ctgraph*.json).
  const int depth = which + 1;
  const int images = 1 << (depth + 2);
  const int waits_end = (1 << (depth + 1)), decisions_end = waits_end + (1 << depth) - 1;
  const Json config = ParseYaml(
      "general_seed: 2\n"
      "graph_shape: {depth: " +
      std::to_string(depth) +
      ", branching_factor: 2, wait_prob: 0.0}\n"
      "reward: {crash_reward_value: -0.01}\n"
      "observations: {MDP_decision_s: true, MDP_wait_s: true, "
      "wait_states: [2, " +
      std::to_string(waits_end) + "], decision_states: [" + std::to_string(waits_end + 1) + ", " +
      std::to_string(decisions_end) + "], graph_ends: [" + std::to_string(decisions_end + 1) +
      ", " + std::to_string(images - 1) +
      "]}\n"
      "image_dataset: {seed: 1, nr_of_images: " +
      std::to_string(images) + "}\nobservation: onehot\n");
  s.make_env = [config] { return env::MakeEnvironment("ctgraph", config); };
  s.spec.obs_dim = images + 1;
  s.spec.head = HeadKind::kCategorical;
  s.spec.action_dim = 3;
  const int64_t hidden[] = {200, 300, 600}, nm[] = {8, 16, 32}, context[] = {5, 10, 20};
  const int64_t meta[] = {20, 40, 20}, batch[] = {20, 25, 60}, test[] = {40, 40, 100};
  s.spec.hidden.assign(2, hidden[which - 1]);
  s.spec.context_dim = context[which - 1];
  s.spec.nm_size = neuromodulated ? nm[which - 1] : 0;
  s.meta_batch = meta[which - 1];
  s.batch = batch[which - 1];
  s.test_batch = test[which - 1];
  return s;
}

std::vector<float> InitialTheta(const Setting& s) {
  MetaPolicy policy(s.spec, at::make_generator<at::CPUGeneratorImpl>(42));
  std::vector<float> theta(static_cast<size_t>(policy->num_parameters()));
  policy->CopyParametersTo(theta.data());
  return theta;
}

std::unique_ptr<MetaTrainer> MakeTrainer(
    const Setting& s, int warmup, RowDedup dedup = RowDedup::kAuto,
    rl::ShsProduct shs = rl::ShsProduct::kFromConjugateGradient) {
  MetaTrainerOptions options;  // TRPO defaults
  options.dedup = dedup;
  options.trpo.shs = shs;
  options.objective.fast_lr = s.fast_lr;
  options.meta_batch = s.meta_batch;
  options.batch = s.batch;
  auto trainer =
      std::make_unique<MetaTrainer>(MlpLayout(s.spec), InitialTheta(s), s.make_env, options, 42);
  for (int i = 0; i < warmup; ++i) trainer->Iterate(i);
  return trainer;
}

// state.range(0): 0 navigation, 1–3 CT-graph depth 2–4; range(1): 1 NPN, 0 SPN; range(2): 1 the
// default row aggregation (auto), 0 dense rows (`dedup: off`, the engine before aggregation);
// range(3): 1 shs from the CG's products (the default), 0 the reference's extra product.
void BM_CaviaIteration(benchmark::State& state) {
  (void)kSingleThread;
  if (state.range(0) == kCheetah && !CheetahBuilt()) return state.SkipWithError("no MuJoCo");
  const Setting s = MakeSetting(static_cast<int>(state.range(0)), state.range(1) == 1);
  // A cheetah iteration takes a minute: measured from the initial policy.
  const int warmup = state.range(0) == kCheetah ? 0 : 5;
  auto trainer = MakeTrainer(
      s, warmup, state.range(2) == 1 ? RowDedup::kAuto : RowDedup::kOff,
      state.range(3) == 1 ? rl::ShsProduct::kFromConjugateGradient : rl::ShsProduct::kExtraProduct);
  int64_t it = warmup;
  double sampling = 0, baseline = 0, inner = 0, gradient = 0, cg = 0, line = 0, steps = 0,
         tries = 0, rows = 0, valid = 0;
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
    rows += static_cast<double>(st.pre_rows + st.post_rows);
    valid += static_cast<double>(st.pre_steps + st.post_steps);
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["rows_per_step"] = valid > 0 ? rows / valid : 0.0;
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
    ->ArgsProduct({{0, 1, 2, 3}, {1, 0}, {1, 0}, {1, 0}})
    ->ArgNames({"setting", "npn", "dedup", "shs"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_CaviaIteration)
    ->ArgsProduct({{kCheetah}, {1, 0}, {1}, {1}})
    ->ArgNames({"setting", "npn", "dedup", "shs"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_MatmulFloor(benchmark::State& state) {
  (void)kSingleThread;
  if (state.range(0) == kCheetah && !CheetahBuilt()) return state.SkipWithError("no MuJoCo");
  const Setting s = MakeSetting(static_cast<int>(state.range(0)), state.range(1) == 1);
  const int warmup = state.range(0) == kCheetah ? 0 : 5;
  auto trainer = MakeTrainer(s, warmup);
  engine_internal::GemmShapeRecorder recorder;
  engine_internal::GemmShapeRecorder::active = &recorder;
  trainer->Iterate(warmup);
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
    ->ArgsProduct({{0, 1, 2, 3, kCheetah}, {1, 0}})
    ->ArgNames({"setting", "npn"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// One meta-test (20 tasks × test_batch trajectories, 4 inner updates) of the setting's NPN at
// its initial parameters; runs every 10 iterations during training.
void BM_MetaTest(benchmark::State& state) {
  (void)kSingleThread;
  const Setting s = MakeSetting(static_cast<int>(state.range(0)), true);
  MetaTestOptions options;
  options.batch = s.test_batch;
  MetaTester tester(MlpLayout(s.spec), s.make_env, options);
  const auto theta = InitialTheta(s);
  uint64_t seed = 1;
  for (auto _ : state) benchmark::DoNotOptimize(tester.Run(theta, seed++).mean_return.data());
}
BENCHMARK(BM_MetaTest)
    ->DenseRange(0, 3)
    ->ArgName("setting")
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace neuromod::metarl
