// PENN-A's parts of one generation (penna-ct-d2 sizes): a network step (5 passes of the
// reference's 24-neuron network, with and without plasticity), one individual's fitness
// evaluation (4 trials × 100 episodes on the penna CT-graph d2), encoding the distinct
// observations, one generation's autoencoder training (2,560 SGD steps; deduplicated and full
// batches; and the T-maze's conv autoencoder, 2,560 RMSprop steps), reproduction of 600
// individuals, and whole generations of the real system. Run: neuromod_benchmarks
// --benchmark_filter=Penna
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "neuromod/evolution/evaluate.h"
#include "neuromod/evolution/ga.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/nn/runtime.h"
#include "neuromod/systems/penna/penna.h"

namespace neuromod::systems::penna {
namespace {

Json D2Config() { return CtGraphEnvConfig(2); }

// A generation-0 individual of the reference's shape (24 rows, 7 targets, 3 modulatory).
evolution::Genome ReferenceGenome(uint64_t seed) {
  Rng rng(seed);
  return evolution::RandomInitialGenome(16, 1, 3, 3, 10.0, rng);
}

void BM_PennaNetworkStep(benchmark::State& state) {
  const auto phenotype = evolution::MakePhenotype(ReferenceGenome(3), state.range(0) != 0);
  evolution::Network net;
  net.Reset(phenotype);
  std::vector<float> input(16, 0.5f);
  Rng rng(1);
  float sum = 0;
  for (auto _ : state) sum += net.Step(input.data(), 5, 0.001f, rng);
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations() * 5);  // passes
}
BENCHMARK(BM_PennaNetworkStep)->Arg(1)->Arg(0)->ArgName("plastic");

void BM_PennaEvaluateIndividual(benchmark::State& state) {
  auto env = evolution::MakeTaskEnvironment("ctgraph", D2Config());
  Rng rng(2);
  evolution::InputTable inputs{16, {}};
  for (int i = 0; i < 16 * env->num_observations(); ++i) {
    inputs.values.push_back(rng.Bernoulli(0.3) ? 1.0f : 0.0f);
  }
  evolution::ScheduleOptions o;
  const auto schedule = evolution::DrawSchedule(o, rng);
  std::vector<evolution::Phenotype> population;
  for (int i = 0; i < 64; ++i) population.push_back(evolution::MakePhenotype(ReferenceGenome(i)));
  evolution::Network net;
  std::vector<uint16_t> observed;
  int64_t steps = 0, episodes = 0;
  size_t k = 0;
  for (auto _ : state) {
    observed.clear();
    const auto& individual = population[k % population.size()];
    const auto r = evolution::EvaluateIndividual(individual, *env, schedule, 100, inputs, {}, k,
                                                 net, &observed);
    ++k;
    steps += r.steps;
    episodes += r.episodes;
  }
  state.counters["steps_per_episode"] = static_cast<double>(steps) / static_cast<double>(episodes);
  state.counters["episodes/s"] =
      benchmark::Counter(static_cast<double>(episodes), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PennaEvaluateIndividual)->Unit(benchmark::kMicrosecond);

void BM_PennaEncodeDistinctObservations(benchmark::State& state) {
  torch::set_num_threads(1);
  auto env = evolution::MakeTaskEnvironment("ctgraph", D2Config());
  Autoencoder ae({}, 1);
  const int n = env->num_observations();
  std::vector<uint8_t> pixels;
  for (int id = 0; id < n; ++id) {
    const auto o = env->observation(id);
    pixels.insert(pixels.end(), o.begin(), o.end());
  }
  std::vector<float> latents(static_cast<size_t>(16 * n));
  for (auto _ : state) ae.Encode(pixels, n, latents);
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_PennaEncodeDistinctObservations)->Unit(benchmark::kMicrosecond);

// The four autoencoder-step variants: deduplicated or full batches × hand-written or LibTorch.
void DedupAndFusedVariants(benchmark::internal::Benchmark* b) {
  b->Args({1, 1})->Args({0, 1})->Args({1, 0})->Args({0, 0})->ArgNames({"dedup", "fused"});
  b->Unit(benchmark::kMillisecond);
}

void BM_PennaAutoencoderGeneration(benchmark::State& state) {
  torch::set_num_threads(1);
  nn::SetBlasThreads(1);  // as PennaRun: OpenBLAS's idle pool spins between tiny GEMMs
  auto env = evolution::MakeTaskEnvironment("ctgraph", D2Config());
  AutoencoderOptions o;
  o.deduplicate_batches = state.range(0) != 0;
  o.fused = state.range(1) != 0;
  Autoencoder ae(o, 1);
  // A full buffer of the d2 observation mix (home, wait, decision, leaves).
  evolution::ObservationBuffer buffer(600000);
  std::vector<uint16_t> ids;
  const uint16_t episode[] = {0, 6, 9, 6, 9, 6, 13};
  for (int i = 0; i < 600000 / 7; ++i)
    ids.insert(ids.end(), std::begin(episode), std::end(episode));
  buffer.Push(ids);
  Rng rng(3);
  for (auto _ : state)
    ae.Train(
        buffer, [&](int id) { return env->observation(id); }, rng);
  state.SetItemsProcessed(state.iterations() * 20 * 128);  // SGD steps
}
BENCHMARK(BM_PennaAutoencoderGeneration)->Apply(DedupAndFusedVariants);

// One generation's conv AE training (Table 3.2, 2,560 RMSprop steps of 32 slots) on the buffer
// the penna-tmaze population (800 × 50 episodes, seed 1805) fills in generation 0.
const evolution::ObservationBuffer& TMazeGenerationZeroBuffer() {
  static const auto* buffer = [] {
    PennaOptions o = TMazePreset(TMazeEnvConfig());
    o.threads = ThreadPool::HardwareThreads();
    o.evolution.train_extractor = false;
    evolution::Communicator single;
    PennaRun run(o, single);
    run.RunGeneration();
    return new evolution::ObservationBuffer(run.evolution().buffer());
  }();
  return *buffer;
}

void BM_PennaConvAutoencoderGeneration(benchmark::State& state) {
  torch::set_num_threads(1);
  nn::SetBlasThreads(1);
  const auto& buffer = TMazeGenerationZeroBuffer();
  auto env = evolution::MakeTaskEnvironment("tmaze", TMazeEnvConfig());
  AutoencoderOptions o = TMazePreset(TMazeEnvConfig()).autoencoder;
  o.deduplicate_batches = state.range(0) != 0;
  o.fused = state.range(1) != 0;
  Autoencoder ae(o, 1);
  Rng rng(3);
  for (auto _ : state)
    ae.Train(
        buffer, [&](int id) { return env->observation(id); }, rng);
  state.SetItemsProcessed(state.iterations() * o.epochs * o.batches_per_epoch);  // steps
  // Distinct observations per 32-slot batch (the deduplicated step's rows), over 2,560 batches.
  Rng sample(4);
  std::vector<uint16_t> ids;
  double distinct = 0;
  for (int b = 0; b < 2560; ++b) {
    buffer.SampleIds(o.batch_size, sample, ids);
    std::sort(ids.begin(), ids.end());
    distinct += static_cast<double>(std::unique(ids.begin(), ids.end()) - ids.begin());
  }
  state.counters["rows/batch"] = o.deduplicate_batches ? distinct / 2560.0 : o.batch_size;
}
BENCHMARK(BM_PennaConvAutoencoderGeneration)->Apply(DedupAndFusedVariants);

void BM_PennaReproduce(benchmark::State& state) {
  evolution::GaOptions o;
  const auto parents = evolution::InitialPopulation(o, 1);
  std::vector<double> fitness(600);
  Rng rng(4);
  for (auto& f : fitness) f = rng.Uniform(-40.0, 96.0);
  for (auto _ : state) {
    const auto selection = evolution::SelectParents(fitness, 5, true, rng);
    const auto plan = evolution::PlanNextGeneration(selection, 600, 5, 0.1, rng);
    std::vector<evolution::Genome> next;
    next.reserve(plan.size());
    for (size_t c = 0; c < plan.size(); ++c)
      next.push_back(evolution::MakeChild(plan[c], parents, o, c));
    benchmark::DoNotOptimize(next.data());
  }
}
BENCHMARK(BM_PennaReproduce)->Unit(benchmark::kMillisecond);

// Whole generations of penna-ct-d2 (population 600, 4 × 100 episodes) on all threads: the
// first `range(0)` generations from the start of the run.
void BM_PennaCtD2Generations(benchmark::State& state) {
  const int generations = static_cast<int>(state.range(0));
  PennaOptions o = CtGraphPreset(2, D2Config());
  o.threads = ThreadPool::HardwareThreads();
  o.evolution.generations = generations + 1;  // the last one would skip training
  double encode = 0, evaluate = 0, reproduce = 0, train = 0;
  int64_t episodes = 0;
  for (auto _ : state) {
    evolution::Communicator single;
    PennaRun run(o, single);
    for (int g = 0; g < generations; ++g) {
      const auto s = run.RunGeneration();
      encode += s.seconds_encode;
      evaluate += s.seconds_evaluate;
      reproduce += s.seconds_reproduce;
      train += s.seconds_train;
      episodes += s.episodes;
    }
  }
  const double n = static_cast<double>(state.iterations() * generations);
  state.counters["encode_s/gen"] = encode / n;
  state.counters["evaluate_s/gen"] = evaluate / n;
  state.counters["reproduce_s/gen"] = reproduce / n;
  state.counters["train_s/gen"] = train / n;
  state.counters["episodes/s"] =
      benchmark::Counter(static_cast<double>(episodes), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PennaCtD2Generations)->Arg(3)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace neuromod::systems::penna
