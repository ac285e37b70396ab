#include "neuromod/evolution/genome.h"

#include <algorithm>
#include <cmath>

#include "neuromod/core/error.h"

namespace neuromod::evolution {

int Genome::CountType(NeuronType type) const {
  return static_cast<int>(std::count(types.begin() + input_rows(), types.end(), type));
}

Genome ZeroGenome(int num_inputs, int num_outputs, int standard, int modulatory) {
  if (num_inputs < 0 || num_outputs < 1 || standard < 0 || modulatory < 0) {
    throw UsageError(internal::Concat("genome: invalid neuron counts (inputs ", num_inputs,
                                      ", outputs ", num_outputs, ", standard ", standard,
                                      ", modulatory ", modulatory, ")"));
  }
  Genome g;
  g.num_inputs = num_inputs;
  g.num_outputs = num_outputs;
  g.types.assign(static_cast<size_t>(num_inputs + 1 + num_outputs + standard),
                 NeuronType::kStandard);
  g.types.resize(g.types.size() + static_cast<size_t>(modulatory), NeuronType::kModulatory);
  g.weights.assign(static_cast<size_t>(g.rows()) * static_cast<size_t>(g.targets()), 0.0);
  return g;
}

Genome RandomInitialGenome(int num_inputs, int num_outputs, int standard, int modulatory,
                           double precision, Rng& rng) {
  Genome g = ZeroGenome(num_inputs, num_outputs, standard, modulatory);
  // The reference's rule genes are a float32 array (np.random.uniform(...).astype(np.float32)).
  for (double& gene : g.rule) gene = static_cast<float>(rng.Uniform(-1.0, 1.0));
  Mutate(g, precision, rng);
  return g;
}

double MutationStep(double u, double precision) {
  if (u == 0.0) return 0.0;
  return u > 0.0 ? std::exp(-precision * u) : -std::exp(precision * u);
}

void Mutate(Genome& genome, double precision, Rng& rng) {
  auto step = [&](double& gene) {
    gene = std::clamp(gene + MutationStep(rng.Uniform(-1.0, 1.0), precision), -1.0, 1.0);
  };
  for (double& gene : genome.weights) step(gene);
  // Rule genes stay float32 values, as in the reference (float32 array += float64 steps).
  for (double& gene : genome.rule) {
    const double u = rng.Uniform(-1.0, 1.0);
    gene = std::clamp(static_cast<double>(static_cast<float>(gene + MutationStep(u, precision))),
                      -1.0, 1.0);
  }
}

namespace {
// Copies `g`'s weights into a rows × targets matrix with one extra row and column (zeros).
std::vector<double> Grown(const Genome& g) {
  const int rows = g.rows(), cols = g.targets();
  std::vector<double> w(static_cast<size_t>(rows + 1) * static_cast<size_t>(cols + 1), 0.0);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      w[static_cast<size_t>(r) * static_cast<size_t>(cols + 1) + static_cast<size_t>(c)] =
          g.weight(r, c);
    }
  }
  return w;
}
}  // namespace

void InsertNeuron(Genome& genome, NeuronType type) {
  genome.weights = Grown(genome);
  genome.types.push_back(type);
}

void DuplicateNeuron(Genome& genome, int target) {
  NEUROMOD_CHECK(target >= 0 && target < genome.targets(), "neuron ", target);
  const int source_row = genome.input_rows() + target;
  const int old_cols = genome.targets();
  const int old_rows = genome.rows();
  std::vector<double> w = Grown(genome);
  const size_t stride = static_cast<size_t>(old_cols + 1);
  // New column (incoming links of the copy) = the original's column over the old rows.
  for (int r = 0; r < old_rows; ++r) {
    w[static_cast<size_t>(r) * stride + static_cast<size_t>(old_cols)] = genome.weight(r, target);
  }
  // New row (outgoing links of the copy) = the original's row; its own self link stays 0.
  for (int c = 0; c < old_cols; ++c) {
    w[static_cast<size_t>(old_rows) * stride + static_cast<size_t>(c)] =
        genome.weight(source_row, c);
  }
  genome.weights = std::move(w);
  genome.types.push_back(genome.types[static_cast<size_t>(source_row)]);
}

void DeleteNeuron(Genome& genome, int target) {
  NEUROMOD_CHECK(target >= 0 && target < genome.targets(), "neuron ", target);
  if (target < genome.num_outputs) return;
  const int row = genome.input_rows() + target;
  const int rows = genome.rows(), cols = genome.targets();
  std::vector<double> w;
  w.reserve(static_cast<size_t>(rows - 1) * static_cast<size_t>(cols - 1));
  for (int r = 0; r < rows; ++r) {
    if (r == row) continue;
    for (int c = 0; c < cols; ++c) {
      if (c != target) w.push_back(genome.weight(r, c));
    }
  }
  genome.weights = std::move(w);
  genome.types.erase(genome.types.begin() + row);
}

void ApplyTopologyOperators(Genome& genome, const TopologyOptions& options, Rng& rng) {
  if (rng.Bernoulli(options.insert_probability)) {
    InsertNeuron(genome, rng.Bernoulli(options.modulatory_insert_share) ? NeuronType::kModulatory
                                                                        : NeuronType::kStandard);
  }
  if (rng.Bernoulli(options.duplicate_probability)) {
    DuplicateNeuron(genome, static_cast<int>(rng.Below(static_cast<uint64_t>(genome.targets()))));
  }
  if (rng.Bernoulli(options.delete_probability) && genome.num_outputs < genome.targets()) {
    const auto choices = static_cast<uint64_t>(genome.targets() - genome.num_outputs);
    DeleteNeuron(genome, genome.num_outputs + static_cast<int>(rng.Below(choices)));
  }
}

Genome CrossoverChild(const Genome& first, const Genome& second, Rng& rng) {
  NEUROMOD_CHECK(first.num_inputs == second.num_inputs, "crossover of different input sizes");
  const int rows = std::min(first.rows(), second.rows());
  const int cols = std::min(first.targets(), second.targets());
  Genome child = first;
  const int split = static_cast<int>(rng.Between(1, rows - 1));
  for (int r = split; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) child.weight(r, c) = second.weight(r, c);
  }
  for (int i = 0; i < kRuleGenes; ++i) {
    if (rng.Bernoulli(0.5))
      child.rule[static_cast<size_t>(i)] = second.rule[static_cast<size_t>(i)];
  }
  return child;
}

}  // namespace neuromod::evolution
