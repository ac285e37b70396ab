// The genetic algorithm of PENN-A (thesis §3.5.1; reference dlpbc/penn-a 1f11e03,
// `core/evolution.py` Evolution.selection / produce_next_generation and `core/agent.py`).
//
// Selection: an offset r ~ U{0..segment−1}; individuals 0..r−1 each leave one child of
// themselves; then segments [r, r+5), [r+5, r+10), … (the last truncated at the population
// size) each have their best (first index on ties, fitness compared in float32) leave `segment`
// children. Each child is a clone with probability 1 − p_crossover, else the crossover child
// with a uniformly drawn partner (possibly itself); either way it then gets the topology
// operators and Mutate(P = 180). With elitism the global best is inserted unchanged at its own
// index (before the child produced at that position); the list is cut to the population size.
// The plan (who begets whom) is drawn from the generation's stream; each child is then built
// from its own derived stream, so children can be built in parallel with identical results.
#ifndef NEUROMOD_EVOLUTION_GA_H_
#define NEUROMOD_EVOLUTION_GA_H_

#include <cstdint>
#include <span>
#include <vector>

#include "neuromod/core/rng.h"
#include "neuromod/evolution/genome.h"

namespace neuromod::evolution {

struct GaOptions {
  int population = 600;
  int segment_size = 5;
  double crossover_probability = 0.1;
  bool elitism = true;
  double precision = 180.0;         // offspring mutation
  double initial_precision = 10.0;  // generation 0 (mutation of the zero genome)
  TopologyOptions topology;
  // The initial network (reference CT-graph: 3 standard + 3 modulatory; T-maze: 2 + 2).
  int num_inputs = 16;
  int num_outputs = 1;
  int standard_neurons = 3;
  int modulatory_neurons = 3;
};

// Throws UsageError for a population smaller than a segment or other impossible settings.
void ValidateGaOptions(const GaOptions& options);

std::vector<Genome> InitialPopulation(const GaOptions& options, uint64_t seed);

struct Selection {
  int offset = 0;
  std::vector<int> winners;  // one per segment
  int elite = -1;            // global best, -1 without elitism
};
Selection SelectParents(std::span<const double> fitness, int segment_size, bool elitism, Rng& rng);

// How one member of the next generation is made.
struct ChildPlan {
  int parent = 0;
  int partner = -1;    // crossover partner, -1 for a clone
  bool elite = false;  // the unchanged elite (parent = the elite's index)
};
// `segment_size` children per winner.
std::vector<ChildPlan> PlanNextGeneration(const Selection& selection, int population,
                                          int segment_size, double crossover_probability, Rng& rng);

// Builds the child of `plan` from `parents` with its own stream `seed`.
Genome MakeChild(const ChildPlan& plan, const std::vector<Genome>& parents,
                 const GaOptions& options, uint64_t seed);

}  // namespace neuromod::evolution

#endif  // NEUROMOD_EVOLUTION_GA_H_
