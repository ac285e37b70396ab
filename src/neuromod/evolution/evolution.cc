#include "neuromod/evolution/evolution.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/core/timing.h"

namespace neuromod::evolution {
namespace {

// Stream ids under the run seed.
constexpr uint64_t kInitialPopulationStream = 1;
constexpr uint64_t kScheduleStream = 2;
constexpr uint64_t kNoiseStream = 3;
constexpr uint64_t kSelectionStream = 4;
constexpr uint64_t kChildStream = 5;
constexpr uint64_t kExtractorStream = 6;

uint64_t GenerationSeed(uint64_t seed, uint64_t stream, int generation) {
  return DeriveSeed(DeriveSeed(seed, stream), static_cast<uint64_t>(generation));
}

}  // namespace

GenerationStats PopulationStats(const std::vector<double>& fitness) {
  GenerationStats s;
  if (fitness.empty()) return s;
  s.best_index =
      static_cast<int>(std::max_element(fitness.begin(), fitness.end()) - fitness.begin());
  s.best = fitness[static_cast<size_t>(s.best_index)];
  s.worst = *std::min_element(fitness.begin(), fitness.end());
  double sum = 0.0;
  for (double f : fitness) sum += f;
  s.mean = sum / static_cast<double>(fitness.size());
  double squares = 0.0;
  for (double f : fitness) squares += (f - s.mean) * (f - s.mean);
  s.std = std::sqrt(squares / static_cast<double>(fitness.size()));
  return s;
}

Evolution::Evolution(const EvolutionOptions& options, std::string env_name, Json env_config,
                     FeatureExtractor& extractor, ThreadPool& pool, Communicator& comm)
    : options_(options),
      extractor_(extractor),
      pool_(pool),
      comm_(comm),
      buffer_(static_cast<int64_t>(options.ga.population) * options.schedule.episodes *
              options.buffer_factor) {
  ValidateGaOptions(options_.ga);
  ValidateScheduleOptions(options_.schedule);
  if (options_.generations < 0) {
    throw UsageError(
        internal::Concat("evolution: generations ", options_.generations, " must be >= 0"));
  }
  if (extractor_.latent_size() != options_.ga.num_inputs) {
    throw UsageError(internal::Concat("evolution: the feature extractor has ",
                                      extractor_.latent_size(), " latents; the network ",
                                      options_.ga.num_inputs, " inputs"));
  }
  for (int w = 0; w < pool_.size(); ++w) {
    envs_.push_back(MakeTaskEnvironment(env_name, env_config));
    networks_.emplace_back(64, options_.evaluation.precision);
  }
  if (envs_[0]->num_goals() != options_.schedule.num_goals) {
    throw UsageError(internal::Concat("evolution: the schedule has ", options_.schedule.num_goals,
                                      " goals; the environment ", envs_[0]->num_goals()));
  }
  if (envs_[0]->num_observations() > 65535) {
    throw UsageError("evolution: more than 65535 distinct observations");
  }
  population_ = InitialPopulation(options_.ga, DeriveSeed(options_.seed, kInitialPopulationStream));
}

void Evolution::EncodeObservations() {
  TaskEnvironment& env = *envs_[0];
  const int n = env.num_observations();
  const size_t bytes = env.observation_space().bytes();
  std::vector<uint8_t> pixels(bytes * static_cast<size_t>(n));
  for (int id = 0; id < n; ++id) {
    const auto o = env.observation(id);
    std::copy(o.begin(), o.end(),
              pixels.begin() + static_cast<ptrdiff_t>(bytes * static_cast<size_t>(id)));
  }
  const int latent = extractor_.latent_size();
  std::vector<float> latents(static_cast<size_t>(n * latent));
  extractor_.Encode(pixels, n, latents);
  inputs_.num_inputs = latent;
  inputs_.values.resize(latents.size());
  for (int id = 0; id < n; ++id) {
    const auto offset = static_cast<size_t>(id * latent);
    LatentToInput(std::span<const float>(latents).subspan(offset, static_cast<size_t>(latent)),
                  std::span<float>(inputs_.values).subspan(offset, static_cast<size_t>(latent)));
  }
}

GenerationStats Evolution::RunGeneration() {
  NEUROMOD_CHECK(!done(), "RunGeneration after the last generation");
  using Clock = std::chrono::steady_clock;
  const int g = generation_;
  const int n = options_.ga.population;
  Rng schedule_rng(GenerationSeed(options_.seed, kScheduleStream, g));
  schedule_ = DrawSchedule(options_.schedule, schedule_rng);

  auto t = Clock::now();
  EncodeObservations();
  const double seconds_encode = SecondsSince(t);

  // Evaluate this rank's block.
  t = Clock::now();
  const auto [begin, end] = comm_.BlockOf(comm_.rank(), n);
  const int mine = end - begin;
  observed_.resize(static_cast<size_t>(mine));
  std::vector<double> my_fitness(static_cast<size_t>(mine));
  std::vector<int64_t> my_counts(static_cast<size_t>(2 * mine));
  const uint64_t noise_seed = GenerationSeed(options_.seed, kNoiseStream, g);
  pool_.ParallelFor(mine, [&](int64_t k, int worker) {
    const auto i = static_cast<size_t>(begin + k);
    const Phenotype phenotype = MakePhenotype(population_[i], options_.plasticity);
    auto& observed = observed_[static_cast<size_t>(k)];
    observed.clear();
    const EvaluationResult r = EvaluateIndividual(
        phenotype, *envs_[static_cast<size_t>(worker)], schedule_, options_.schedule.episodes,
        inputs_, options_.evaluation, DeriveSeed(noise_seed, i),
        networks_[static_cast<size_t>(worker)], &observed);
    my_fitness[static_cast<size_t>(k)] = r.fitness;
    my_counts[static_cast<size_t>(2 * k)] = r.episodes;
    my_counts[static_cast<size_t>(2 * k + 1)] = r.steps;
  });
  fitness_ = comm_.AllGather(my_fitness);
  const std::vector<int64_t> counts = comm_.AllGather(my_counts);
  const double seconds_evaluate = SecondsSince(t);

  GenerationStats stats = PopulationStats(fitness_);
  stats.generation = g;
  stats.optimal = OptimalFitness(schedule_, options_.schedule.episodes, options_.schedule.num_goals,
                                 options_.goal_reward);
  for (size_t k = 0; k < counts.size(); k += 2) {
    stats.episodes += counts[k];
    stats.steps += counts[k + 1];
  }
  for (double f : fitness_) {
    if (!std::isfinite(f)) throw RuntimeFailure("evolution: a fitness value is not finite");
  }
  best_ = population_[static_cast<size_t>(stats.best_index)];
  stats.seconds_encode = seconds_encode;
  stats.seconds_evaluate = seconds_evaluate;
  ++generation_;
  if (done()) return stats;

  // Reproduce.
  t = Clock::now();
  Rng selection_rng(GenerationSeed(options_.seed, kSelectionStream, g));
  const Selection selection =
      SelectParents(fitness_, options_.ga.segment_size, options_.ga.elitism, selection_rng);
  const std::vector<ChildPlan> plan = PlanNextGeneration(
      selection, n, options_.ga.segment_size, options_.ga.crossover_probability, selection_rng);
  std::vector<Genome> next(plan.size());
  const uint64_t child_seed = GenerationSeed(options_.seed, kChildStream, g);
  pool_.ParallelFor(static_cast<int64_t>(plan.size()), [&](int64_t c, int) {
    const auto k = static_cast<size_t>(c);
    next[k] = MakeChild(plan[k], population_, options_.ga, DeriveSeed(child_seed, k));
  });
  population_ = std::move(next);
  stats.seconds_reproduce = SecondsSince(t);

  // Observation buffer (every rank holds the same, in individual order) and extractor training.
  t = Clock::now();
  std::vector<uint16_t> local;
  for (const auto& o : observed_) local.insert(local.end(), o.begin(), o.end());
  const std::vector<uint16_t> all = comm_.AllGather(local);
  buffer_.Push(all);
  if (options_.train_extractor) {
    Rng extractor_rng(GenerationSeed(options_.seed, kExtractorStream, g));
    TaskEnvironment& env = *envs_[0];
    stats.extractor_loss = extractor_.Train(
        buffer_, [&env](int id) { return env.observation(id); }, extractor_rng);
    if (buffer_.size() > 0 && !std::isfinite(stats.extractor_loss)) {
      throw RuntimeFailure("evolution: the feature extractor's loss is not finite");
    }
  }
  stats.seconds_train = SecondsSince(t);
  return stats;
}

Evolution::State Evolution::GetState() const {
  return {generation_, population_, best_, buffer_.slots(), buffer_.position(), buffer_.size()};
}

void Evolution::SetState(State state) {
  if (state.generation < 0 || state.generation > options_.generations ||
      static_cast<int>(state.population.size()) != options_.ga.population) {
    throw UsageError("evolution: the checkpoint does not match the run's options");
  }
  generation_ = state.generation;
  population_ = std::move(state.population);
  best_ = std::move(state.best);
  buffer_.Restore(std::move(state.buffer_slots), state.buffer_position, state.buffer_level);
}

}  // namespace neuromod::evolution
