#include "neuromod/evolution/genome.h"

#include <gtest/gtest.h>

#include <cmath>

namespace neuromod::evolution {
namespace {
namespace genome_test {

// rows [in, bias, out, h], targets [out, h]; weight(r, c) = 10·r + c + 1 (distinct markers,
// outside the gene range on purpose: the operators only move genes).
Genome Marked() {
  Genome g = ZeroGenome(1, 1, 1, 0);
  for (int r = 0; r < g.rows(); ++r) {
    for (int c = 0; c < g.targets(); ++c) g.weight(r, c) = 10 * r + c + 1;
  }
  return g;
}

TEST(Genome, LayoutOfTheZeroGenome) {
  const Genome g = ZeroGenome(16, 1, 3, 3);
  EXPECT_EQ(g.rows(), 24);  // 16 inputs + bias + out + 3 + 3 (reference CT-graph layout)
  EXPECT_EQ(g.targets(), 7);
  EXPECT_EQ(g.weights.size(), 24u * 7u);
  EXPECT_EQ(g.target_type(0), NeuronType::kStandard);
  EXPECT_EQ(g.target_type(3), NeuronType::kStandard);
  EXPECT_EQ(g.target_type(4), NeuronType::kModulatory);
  EXPECT_EQ(g.CountType(NeuronType::kModulatory), 3);
}

TEST(Mutation, StepIsSignedExponential) {
  EXPECT_DOUBLE_EQ(MutationStep(0.5, 180), std::exp(-90.0));
  EXPECT_DOUBLE_EQ(MutationStep(-0.01, 10), -std::exp(-0.1));  // −0.904837
  EXPECT_EQ(MutationStep(0.0, 10), 0.0);
}

TEST(Mutation, EveryGeneMovesByTheDrawnStepAndIsClipped) {
  Genome g = ZeroGenome(1, 1, 0, 0);  // 3 rows × 1 target
  g.weights = {0.95, -0.95, 0.2};
  g.rule = {0.0, 0.0, 0.0, 0.0, 0.0};
  Genome mutated = g;
  Rng rng(42), replay(42);
  Mutate(mutated, 10.0, rng);
  // The same draws in the same order (weights row-major, then the rule genes).
  for (size_t i = 0; i < g.weights.size(); ++i) {
    const double expected =
        std::clamp(g.weights[i] + MutationStep(replay.Uniform(-1.0, 1.0), 10.0), -1.0, 1.0);
    EXPECT_DOUBLE_EQ(mutated.weights[i], expected);
  }
  for (size_t i = 0; i < g.rule.size(); ++i) {
    // Rule genes are float32 values, as in the reference.
    EXPECT_EQ(
        mutated.rule[i],
        static_cast<double>(static_cast<float>(MutationStep(replay.Uniform(-1.0, 1.0), 10.0))));
  }
  // Clipping: a +0.99 step from 0.95 ends at 1.
  Genome edge = g;
  edge.weights = {0.95};
  edge.types.resize(2);  // not a valid network; only the gene update matters here
  for (int trial = 0; trial < 200; ++trial) {
    Mutate(edge, 10.0, rng);
    ASSERT_LE(edge.weights[0], 1.0);
    ASSERT_GE(edge.weights[0], -1.0);
  }
}

TEST(Mutation, PrecisionTenGivesAboutFifteenPercentConnections) {
  // Generation 0: the zero genome mutated with P = 10; |10·g³| ≥ 0.1 needs |g| ≥ 0.2154, i.e.
  // exp(−10|u|) ≥ 0.2154, |u| ≤ 0.1535: probability 0.1535 (docs/penna.md gives ~15% for the
  // reference).
  Rng rng(7);
  const Genome g = RandomInitialGenome(16, 1, 3, 3, 10.0, rng);
  int live = 0;
  for (double w : g.weights) live += std::abs(10 * w * w * w) >= 0.1;
  EXPECT_NEAR(static_cast<double>(live) / g.weights.size(), 0.1535, 0.06);
}

TEST(Topology, InsertAppendsAZeroNeuron) {
  Genome g = Marked();
  InsertNeuron(g, NeuronType::kModulatory);
  EXPECT_EQ(g.rows(), 5);
  EXPECT_EQ(g.targets(), 3);
  EXPECT_EQ(g.types.back(), NeuronType::kModulatory);
  for (int r = 0; r < 4; ++r) {
    EXPECT_EQ(g.weight(r, 0), 10 * r + 1);
    EXPECT_EQ(g.weight(r, 1), 10 * r + 2);
    EXPECT_EQ(g.weight(r, 2), 0.0);
  }
  for (int c = 0; c < 3; ++c) EXPECT_EQ(g.weight(4, c), 0.0);
}

TEST(Topology, DuplicateCopiesColumnAndRow) {
  // Before (rows in, bias, out, h; columns out, h):
  //   in [1, 2]  bias [11, 12]  out [21, 22]  h [31, 32]
  // Duplicating h: new column = h's column [2, 12, 22, 32]; new row = h's row + self 0.
  Genome g = Marked();
  DuplicateNeuron(g, 1);
  ASSERT_EQ(g.rows(), 5);
  ASSERT_EQ(g.targets(), 3);
  const double expected[5][3] = {{1, 2, 2}, {11, 12, 12}, {21, 22, 22}, {31, 32, 32}, {31, 32, 0}};
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(g.weight(r, c), expected[r][c]) << r << "," << c;
  }
  EXPECT_EQ(g.types.back(), NeuronType::kStandard);
}

TEST(Topology, DeleteRemovesRowAndColumnButNeverTheOutput) {
  Genome g = Marked();
  DeleteNeuron(g, 0);  // the output: no-op
  EXPECT_EQ(g, Marked());
  DeleteNeuron(g, 1);
  ASSERT_EQ(g.rows(), 3);
  ASSERT_EQ(g.targets(), 1);
  EXPECT_EQ(g.weights, (std::vector<double>{1, 11, 21}));
}

TEST(Topology, OperatorsFireWithTheirProbabilities) {
  TopologyOptions always{1.0, 0.0, 0.0, 0.0};
  Genome g = ZeroGenome(2, 1, 1, 1);
  Rng rng(1);
  ApplyTopologyOperators(g, always, rng);
  EXPECT_EQ(g.targets(), 4);
  EXPECT_EQ(g.types.back(), NeuronType::kStandard);  // modulatory share 0
  TopologyOptions never{0.0, 0.5, 0.0, 0.0};
  const Genome before = g;
  for (int i = 0; i < 50; ++i) ApplyTopologyOperators(g, never, rng);
  EXPECT_EQ(g, before);
  // Deleting from a network with only the output does nothing.
  Genome minimal = ZeroGenome(2, 1, 0, 0);
  TopologyOptions remove{0.0, 0.5, 0.0, 1.0};
  ApplyTopologyOperators(minimal, remove, rng);
  EXPECT_EQ(minimal.targets(), 1);
  // Insert rate over many trials ≈ 0.04 (reference defaults).
  TopologyOptions reference;
  int inserted = 0;
  for (int i = 0; i < 20000; ++i) {
    Genome h = ZeroGenome(2, 1, 1, 1);
    ApplyTopologyOperators(h, {reference.insert_probability, 0.5, 0.0, 0.0}, rng);
    inserted += h.targets() == 4;
  }
  EXPECT_NEAR(inserted / 20000.0, 0.04, 0.006);
}

TEST(Crossover, OnePointOnRowsWithRuleGeneSwap) {
  // first: Marked() (4 × 2); second: 5 × 3 with every gene −k (k = row·10 + col + 1).
  const Genome first = Marked();
  Genome second = Marked();
  InsertNeuron(second, NeuronType::kStandard);
  for (int r = 0; r < second.rows(); ++r) {
    for (int c = 0; c < second.targets(); ++c) second.weight(r, c) = -(10 * r + c + 1);
  }
  second.rule = {-1, -2, -3, -4, -5};
  Genome f = first;
  f.rule = {1, 2, 3, 4, 5};
  Rng rng(3), replay(3);
  const Genome child = CrossoverChild(f, second, rng);
  const int split = static_cast<int>(replay.Between(1, 3));  // rows_small = 4 → [1, 3]
  ASSERT_EQ(child.rows(), 4);  // the child keeps the first parent's shape and types
  EXPECT_EQ(child.types, first.types);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 2; ++c) {
      const double expected = r < split ? 10 * r + c + 1 : -(10 * r + c + 1);
      EXPECT_EQ(child.weight(r, c), expected) << "split " << split << " at " << r << "," << c;
    }
  }
  for (int i = 0; i < kRuleGenes; ++i) {
    const bool swapped = replay.Bernoulli(0.5);
    EXPECT_EQ(child.rule[static_cast<size_t>(i)], swapped ? -(i + 1) : (i + 1));
  }
}

}  // namespace genome_test
}  // namespace
}  // namespace neuromod::evolution
