// The genome of an evolved neuromodulated network (thesis §3.4.2, after Soltoggio et al. 2008;
// reference dlpbc/penn-a 1f11e03, `core/agent.py` class BaseAgent) and its genetic operators.
//
// Neurons are laid out as [inputs | bias | output(s) | other neurons]: N rows in total, of which
// the last M = N − inputs − 1 are "non-input" neurons (the only ones that receive connections).
// The connection genome is a dense N × M matrix of genes in [−1, 1] (row = source neuron, column
// = target non-input neuron; self and recurrent links allowed); connectivity comes only from the
// genotype→phenotype threshold (phenotype.h). Each neuron has a type (standard or modulatory;
// inputs, bias and outputs are standard), and the network has one set of plasticity-rule genes
// [A, B, C, D, η]. Genetic operators (all draws from the caller's Rng):
//  - Mutate(P): every gene g += sign(u)·exp(−P|u|), u ~ U(−1, 1), then clip to [−1, 1];
//  - insert: append an all-zero neuron of a uniformly chosen type;
//  - duplicate: copy a non-input neuron's incoming column and outgoing row; the copy's self link
//    is 0 and both original→copy and copy→original carry the original's self weight;
//  - delete: remove a non-input, non-output neuron (its row and column);
//  - one-point row crossover with per-gene swap of the rule genes.
#ifndef NEUROMOD_EVOLUTION_GENOME_H_
#define NEUROMOD_EVOLUTION_GENOME_H_

#include <array>
#include <cstdint>
#include <vector>

#include "neuromod/core/rng.h"

namespace neuromod::evolution {

enum class NeuronType : uint8_t { kStandard = 0, kModulatory = 1 };

// Rule genes, in the reference's order.
enum RuleGene { kRuleA = 0, kRuleB = 1, kRuleC = 2, kRuleD = 3, kRuleEta = 4 };
inline constexpr int kRuleGenes = 5;

struct Genome {
  int num_inputs = 0;             // inputs without the bias
  int num_outputs = 1;            // outputs are the first non-input neurons
  std::vector<NeuronType> types;  // rows(): every neuron, inputs and bias included
  std::vector<double> weights;    // rows() × targets(), row-major
  std::array<double, kRuleGenes> rule{};

  int rows() const { return static_cast<int>(types.size()); }
  int input_rows() const { return num_inputs + 1; }
  int targets() const { return rows() - input_rows(); }
  double& weight(int row, int target) {
    return weights[static_cast<size_t>(row) * static_cast<size_t>(targets()) +
                   static_cast<size_t>(target)];
  }
  double weight(int row, int target) const {
    return weights[static_cast<size_t>(row) * static_cast<size_t>(targets()) +
                   static_cast<size_t>(target)];
  }
  // Type of non-input neuron `target` (0 = first output).
  NeuronType target_type(int target) const {
    return types[static_cast<size_t>(input_rows() + target)];
  }
  int CountType(NeuronType type) const;
  bool operator==(const Genome&) const = default;
};

// The all-zero genome (rule genes zero too) with `standard` + `modulatory` other neurons, sorted
// by type after the outputs.
Genome ZeroGenome(int num_inputs, int num_outputs, int standard, int modulatory);

// Generation-0 individual, as the reference's Agent constructor without a genome: zero weight
// genes, rule genes U(−1, 1), then Mutate(precision) (P = 10) on every gene.
Genome RandomInitialGenome(int num_inputs, int num_outputs, int standard, int modulatory,
                           double precision, Rng& rng);

// g += sign(u)·exp(−P·|u|) with u ~ U(−1, 1) for every weight gene (row-major order) then every
// rule gene, each clipped to [−1, 1]; rule genes are rounded to float32 (the reference keeps them
// in a float32 array), weight genes stay double (a float64 array there).
void Mutate(Genome& genome, double precision, Rng& rng);
// The mutation step for one uniform draw u in (−1, 1): sign(u)·exp(−P·|u|) (0 for u = 0).
double MutationStep(double u, double precision);

void InsertNeuron(Genome& genome, NeuronType type);
// `target` indexes non-input neurons (0 = the first output).
void DuplicateNeuron(Genome& genome, int target);
// Deleting an output is a no-op, as in the reference.
void DeleteNeuron(Genome& genome, int target);

struct TopologyOptions {
  double insert_probability = 0.04;
  double modulatory_insert_share = 0.5;  // type of an inserted neuron: modulatory with this p
  double duplicate_probability = 0.02;
  double delete_probability = 0.06;
};
// One Bernoulli trial each, in the reference's order: insert, duplicate (uniform non-input
// neuron, outputs included), delete (uniform non-output non-input neuron, if any).
void ApplyTopologyOperators(Genome& genome, const TopologyOptions& options, Rng& rng);

// One-point crossover on source rows; returns the first child before mutation. The split is
// uniform in [1, rows_small − 1]; rows split..rows_small−1 (columns of the smaller genome) of
// `first` take the other parent's rows; each rule gene is taken from `second` with p = 0.5. The
// child keeps `first`'s neuron types and counts.
Genome CrossoverChild(const Genome& first, const Genome& second, Rng& rng);

}  // namespace neuromod::evolution

#endif  // NEUROMOD_EVOLUTION_GENOME_H_
