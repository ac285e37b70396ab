// One PEARL training iteration's cost, phase by phase (thesis Table 4.3 shapes for cheetah-vel:
// meta-batch 16 × batch 256 = 4096 SAC rows, 16 × 100 context transitions, obs 20, action 6,
// latent 5, [300]×3 policy/Q/V, [200]×3 encoder):
//   - BM_PearlTrainStep: one PearlLearner::TrainStep (encoder + SAC losses, backward, 5 Adam
//     steps, target update) on a synthetic batch; an iteration is 2000 of them;
//   - BM_PearlFastTrainStep: the same step hand-differentiated (fast/pearl_step.h) on 1 or 2
//     threads, standard (npn:0) or neuromodulated (npn:1, NM 32) actor;
//   - BM_PearlBatchSampling: drawing one step's batch and context from per-task buffers;
//   - BM_PearlMatmulFloor: the bare single-precision GEMMs the step needs (every forward and
//     backward matrix product autograd runs, at the same shapes), with no elementwise work;
//     the step's distance from it is the autograd/elementwise/optimizer overhead.
// One intra-op thread (a run uses one thread per seed).
#include <ATen/CPUGeneratorImpl.h>
#include <benchmark/benchmark.h>

#include "neuromod/nn/blas.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/nn/runtime.h"
#include "neuromod/rl/sac/replay_buffer.h"
#include "neuromod/systems/metarl/pearl/fast/pearl_step.h"
#include "neuromod/systems/metarl/pearl/pearl_learner.h"

namespace neuromod::metarl {
namespace {

const bool kSingleThread = [] {
  torch::set_num_threads(1);
  nn::SetBlasThreads(1);
  return true;
}();

constexpr int64_t kTasks = 16, kBatch = 256, kContext = 100;
constexpr int64_t kObs = 20, kAct = 6, kLatent = 5, kNet = 300, kEnc = 200;

PearlOptions CheetahVelOptions() {
  PearlOptions o = PearlPreset("cheetah-vel");
  o.embedding_batch_size = o.embedding_mini_batch_size = kContext;
  return o;
}

PearlBatch SyntheticBatch(at::Generator& gen) {
  PearlBatch b;
  b.obs = at::normal(0.0, 1.0, {kTasks, kBatch, kObs}, gen);
  b.actions = at::rand({kTasks, kBatch, kAct}, gen) * 2 - 1;
  b.rewards = at::normal(0.0, 1.0, {kTasks, kBatch, 1}, gen);
  b.next_obs = at::normal(0.0, 1.0, {kTasks, kBatch, kObs}, gen);
  b.terminals = torch::zeros({kTasks, kBatch, 1});
  b.context = at::normal(0.0, 1.0, {kTasks, kContext, kObs + kAct + 1}, gen);
  return b;
}

void BM_PearlTrainStep(benchmark::State& state) {
  (void)kSingleThread;
  PearlLearner learner(CheetahVelOptions(), kObs, kAct, 1);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(2);
  const PearlBatch batch = SyntheticBatch(gen);
  learner.TrainStep(batch);  // as the fast step's benchmark: the first call outside the timing
  for (auto _ : state) benchmark::DoNotOptimize(learner.TrainStep(batch));
  // Seconds of (CPU) time per 2000 steps, i.e. per training iteration.
  state.counters["s_per_iteration_of_2000"] =
      benchmark::Counter(static_cast<double>(state.iterations()) / 2000.0,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PearlTrainStep)->Unit(benchmark::kMillisecond);

void BM_PearlFastTrainStep(benchmark::State& state) {
  (void)kSingleThread;
  const bool npn = state.range(1) == 1;
  PearlOptions options = CheetahVelOptions();
  options.policy = npn ? "npn" : "spn";
  fast::PearlStep step(FastStepShapes(options, kObs, kAct), FastStepHyper(options));
  step.set_threads(static_cast<int>(state.range(0)));
  // Initial weights from the LibTorch modules (a realistic scale; the arithmetic does not care).
  PearlLearner learner(options, kObs, kAct, 1);
  torch::nn::Module* modules[fast::kPearlNets] = {
      learner.encoder().get(), learner.qf1().get(),       learner.qf2().get(),
      learner.vf().get(),      learner.target_vf().get(), learner.policy().get()};
  for (int n = 0; n < fast::kPearlNets; ++n) {
    FlattenTensors(modules[n]->parameters(), step.parameters(static_cast<fast::PearlNet>(n)));
  }
  auto gen = at::make_generator<at::CPUGeneratorImpl>(2);
  const PearlBatch batch = SyntheticBatch(gen);
  const torch::Tensor z_noise = at::normal(0.0, 1.0, {kTasks, kLatent}, gen);
  const torch::Tensor action_noise = at::normal(0.0, 1.0, {kTasks * kBatch, kAct}, gen);
  fast::PearlStepBatch b;
  b.tasks = kTasks;
  b.batch = kBatch;
  b.context = kContext;
  b.obs = batch.obs.data_ptr<float>();
  b.actions = batch.actions.data_ptr<float>();
  b.rewards = batch.rewards.data_ptr<float>();
  b.next_obs = batch.next_obs.data_ptr<float>();
  b.terminals = batch.terminals.data_ptr<float>();
  b.context_rows = batch.context.data_ptr<float>();
  b.z_noise = z_noise.data_ptr<float>();
  b.action_noise = action_noise.data_ptr<float>();
  step.Step(b);  // first use sizes every buffer
  for (auto _ : state) benchmark::DoNotOptimize(step.Step(b));
  // Seconds of wall time per 2000 steps, i.e. per training iteration.
  state.counters["s_per_iteration_of_2000"] =
      benchmark::Counter(static_cast<double>(state.iterations()) / 2000.0,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PearlFastTrainStep)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"threads", "npn"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_PearlBatchSampling(benchmark::State& state) {
  std::vector<rl::sac::ReplayBuffer> buffers;
  Rng rng(3);
  for (int64_t t = 0; t < kTasks; ++t) {
    buffers.emplace_back(kObs, kAct, 1000000);
    std::vector<float> o(kObs), a(kAct);
    for (int i = 0; i < 20000; ++i) {
      for (auto& v : o) v = static_cast<float>(rng.Normal());
      buffers.back().Add(o, a, 0.5f, false, o);
    }
  }
  std::vector<int64_t> idx(kBatch);
  for (auto _ : state) {
    auto obs = torch::empty({kTasks, kBatch, kObs}), act = torch::empty({kTasks, kBatch, kAct});
    auto rew = torch::empty({kTasks, kBatch, 1}), term = torch::empty({kTasks, kBatch, 1});
    auto next = torch::empty({kTasks, kBatch, kObs});
    for (int64_t t = 0; t < kTasks; ++t) {
      buffers[static_cast<size_t>(t)].SampleIndices(rng, idx);
      buffers[static_cast<size_t>(t)].Gather(idx, obs[t].data_ptr<float>(),
                                             act[t].data_ptr<float>(), rew[t].data_ptr<float>(),
                                             term[t].data_ptr<float>(), next[t].data_ptr<float>());
      std::vector<int64_t> cidx(kContext);
      buffers[static_cast<size_t>(t)].SampleIndices(rng, cidx);
    }
    benchmark::DoNotOptimize(obs.data_ptr<float>());
  }
}
BENCHMARK(BM_PearlBatchSampling)->Unit(benchmark::kMicrosecond);

// The GEMMs of one TrainStep. A layer (in → out) on m rows costs a forward m×in·in×out, and in
// backward a weight gradient (out×m·m×in) and, unless it is the network's first layer whose
// input needs no gradient, an input gradient (m×out·out×in).
struct Gemms {
  std::vector<float> a, b, c;
  Gemms() : a(4096 * 320), b(320 * 320), c(4096 * 320) {}
  void Forward(int64_t m, int64_t in, int64_t out) {
    nn::blas::Gemm(false, true, m, out, in, 1.0f, a.data(), in, b.data(), in, 0.0f, c.data(), out);
  }
  void Backward(int64_t m, int64_t in, int64_t out, bool input_grad, bool weight_grad = true) {
    if (weight_grad) {
      nn::blas::Gemm(true, false, out, in, m, 1.0f, c.data(), out, a.data(), in, 0.0f, b.data(),
                     in);
    }
    if (input_grad) {
      nn::blas::Gemm(false, false, m, in, out, 1.0f, c.data(), out, b.data(), in, 0.0f, a.data(),
                     in);
    }
  }
  // An MLP's layers; `first_input_grad` when the gradient must reach its input (Q on ã);
  // `weight_grads` false when only the input needs the gradient (the critics in the policy
  // loss: TrainStep asks autograd for the actor's gradients alone).
  void Mlp(int64_t m, const std::vector<std::pair<int64_t, int64_t>>& layers, bool backward,
           bool first_input_grad, bool weight_grads = true) {
    for (const auto& [in, out] : layers) Forward(m, in, out);
    if (!backward) return;
    for (size_t i = layers.size(); i-- > 0;) {
      Backward(m, layers[i].first, layers[i].second, i > 0 || first_input_grad, weight_grads);
    }
  }
};

void BM_PearlMatmulFloor(benchmark::State& state) {
  Gemms g;
  const int64_t m = kTasks * kBatch, mc = kTasks * kContext;
  const std::vector<std::pair<int64_t, int64_t>> encoder = {
      {kObs + kAct + 1, kEnc}, {kEnc, kEnc}, {kEnc, kEnc}, {kEnc, 2 * kLatent}};
  const std::vector<std::pair<int64_t, int64_t>> policy = {
      {kObs + kLatent, kNet}, {kNet, kNet}, {kNet, kNet}, {kNet, kAct}, {kNet, kAct}};
  const std::vector<std::pair<int64_t, int64_t>> q = {
      {kObs + kAct + kLatent, kNet}, {kNet, kNet}, {kNet, kNet}, {kNet, 1}};
  const std::vector<std::pair<int64_t, int64_t>> v = {
      {kObs + kLatent, kNet}, {kNet, kNet}, {kNet, kNet}, {kNet, 1}};
  for (auto _ : state) {
    g.Mlp(mc, encoder, true, false);
    g.Mlp(m, policy, true, false);
    for (int k = 0; k < 2; ++k) {
      g.Mlp(m, q, true, true);         // Q(s, a, z): critic loss, gradient to z (the encoder)
      g.Mlp(m, q, true, true, false);  // Q(s, ã, z̄): V target, policy loss; gradient to ã
    }
    g.Mlp(m, v, true, false);   // V
    g.Mlp(m, v, false, false);  // target V
    benchmark::DoNotOptimize(g.c.data());
  }
  // Seconds of (CPU) time per 2000 steps, i.e. per training iteration.
  state.counters["s_per_iteration_of_2000"] =
      benchmark::Counter(static_cast<double>(state.iterations()) / 2000.0,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PearlMatmulFloor)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace neuromod::metarl
