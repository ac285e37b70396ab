#include "neuromod/evolution/ga.h"

#include "neuromod/core/error.h"

namespace neuromod::evolution {

void ValidateGaOptions(const GaOptions& o) {
  using internal::Concat;
  if (o.segment_size < 1) {
    throw UsageError(Concat("evolution: segment_size ", o.segment_size, " must be >= 1"));
  }
  if (o.population < o.segment_size) {
    throw UsageError(Concat("evolution: population ", o.population,
                            " is smaller than one tournament segment (", o.segment_size, ")"));
  }
  if (o.num_inputs < 1 || o.num_outputs != 1 || o.standard_neurons < 0 ||
      o.modulatory_neurons < 0) {
    throw UsageError(Concat("evolution: the network needs >= 1 input and exactly 1 output (got ",
                            o.num_inputs, " inputs, ", o.num_outputs, " outputs)"));
  }
}

std::vector<Genome> InitialPopulation(const GaOptions& o, uint64_t seed) {
  std::vector<Genome> population;
  population.reserve(static_cast<size_t>(o.population));
  for (int i = 0; i < o.population; ++i) {
    Rng rng(DeriveSeed(seed, static_cast<uint64_t>(i)));
    population.push_back(RandomInitialGenome(o.num_inputs, o.num_outputs, o.standard_neurons,
                                             o.modulatory_neurons, o.initial_precision, rng));
  }
  return population;
}

namespace {
// argmax with the first index on ties, comparing in float32 as the reference does.
int ArgMax(std::span<const double> fitness, size_t begin, size_t end) {
  size_t best = begin;
  for (size_t i = begin + 1; i < end; ++i) {
    if (static_cast<float>(fitness[i]) > static_cast<float>(fitness[best])) best = i;
  }
  return static_cast<int>(best);
}
}  // namespace

Selection SelectParents(std::span<const double> fitness, int segment_size, bool elitism, Rng& rng) {
  const size_t n = fitness.size();
  NEUROMOD_CHECK(n >= 1 && segment_size >= 1, "selection of ", n, " with segments ", segment_size);
  Selection s;
  s.offset = static_cast<int>(rng.Below(static_cast<uint64_t>(segment_size)));
  size_t start = static_cast<size_t>(s.offset);
  while (true) {
    size_t stop = start + static_cast<size_t>(segment_size);
    const bool last = stop >= n;
    if (last) stop = n;
    s.winners.push_back(ArgMax(fitness, start, stop));
    if (last) break;
    start = stop;
  }
  if (elitism) s.elite = ArgMax(fitness, 0, n);
  return s;
}

std::vector<ChildPlan> PlanNextGeneration(const Selection& selection, int population,
                                          int segment_size, double crossover_probability,
                                          Rng& rng) {
  std::vector<ChildPlan> plan;
  int counter = 0;
  auto add = [&](int parent) {
    if (counter == selection.elite) plan.push_back({selection.elite, -1, true});
    ChildPlan child{parent, -1, false};
    if (rng.Bernoulli(crossover_probability)) {
      child.partner = static_cast<int>(rng.Below(static_cast<uint64_t>(population)));
    }
    plan.push_back(child);
    ++counter;
  };
  for (int i = 0; i < selection.offset; ++i) add(i);
  for (int winner : selection.winners) {
    for (int k = 0; k < segment_size; ++k) add(winner);
  }
  if (static_cast<int>(plan.size()) > population) plan.resize(static_cast<size_t>(population));
  return plan;
}

Genome MakeChild(const ChildPlan& plan, const std::vector<Genome>& parents,
                 const GaOptions& options, uint64_t seed) {
  const Genome& parent = parents[static_cast<size_t>(plan.parent)];
  if (plan.elite) return parent;
  Rng rng(seed);
  Genome child = plan.partner >= 0
                     ? CrossoverChild(parent, parents[static_cast<size_t>(plan.partner)], rng)
                     : parent;
  ApplyTopologyOperators(child, options.topology, rng);
  Mutate(child, options.precision, rng);
  return child;
}

}  // namespace neuromod::evolution
