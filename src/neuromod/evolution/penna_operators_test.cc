// PENN-A's genetic operators against the authors' (thesis §3.4.2, §3.5.1; dlpbc/penn-a 1f11e03,
// `core/agent.py` mutate / _apply_genetic_operators / crossover, `core/evolution.py` selection /
// produce_next_generation). The two draw from different streams, so the test compares outcome
// frequencies over many draws with the ones tools/golden/penna_operators.py measured with the
// reference (testdata/penna_operators.json), and prints the table of docs/penna.md
// ("Operators, ours vs the reference"): `build/penna_operators_test`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>

#include "neuromod/core/config.h"
#include "neuromod/evolution/ga.h"
#include "neuromod/evolution/network.h"

namespace neuromod::evolution {
namespace {
namespace penna_operators_test {

Json Reference() {
  std::ifstream in(std::string(NEUROMOD_SOURCE_DIR) +
                   "/src/neuromod/evolution/testdata/penna_operators.json");
  std::stringstream ss;
  ss << in.rdbuf();
  return Json::parse(ss.str());
}

struct Row {
  std::string what;
  double ours, reference;
  double tolerance;
};

std::vector<Row>& Table() {
  static std::vector<Row> rows;
  return rows;
}

// A share measured from n_ours and n_ref draws: agrees within 5 standard errors (+ 1e-4).
void Share(const std::string& what, double ours, double ref, double n_ours, double n_ref) {
  const double p = std::clamp((ours + ref) / 2, 1e-6, 1 - 1e-6);
  const double tol = 5 * std::sqrt(p * (1 - p) * (1 / n_ours + 1 / n_ref)) + 1e-4;
  Table().push_back({what, ours, ref, tol});
  EXPECT_NEAR(ours, ref, tol) << what;
}
// A mean: agrees within `rel` of the reference.
void Mean(const std::string& what, double ours, double ref, double rel) {
  const double tol = rel * std::abs(ref) + 1e-9;
  Table().push_back({what, ours, ref, tol});
  EXPECT_NEAR(ours, ref, tol) << what;
}

TEST(PennaOperators, MutationSteps) {
  const Json ref = Reference()["mutation"];
  Rng rng(11);
  std::vector<double> d;
  for (int k = 0; k < 400; ++k) {
    Genome g = ZeroGenome(16, 1, 3, 3);
    Mutate(g, 180.0, rng);
    for (double w : g.weights) d.push_back(std::abs(w));
  }
  const double n = static_cast<double>(d.size());
  auto share = [&](double above) {
    return static_cast<double>(
               std::count_if(d.begin(), d.end(), [&](double x) { return x > above; })) /
           n;
  };
  const double ref_n = ref["samples"].get<double>();
  // Heavy-tailed (E|d| = 1/180 = 0.00556, sd 0.052): the sample means of 67,200 draws have a
  // standard error of 0.0002 each, so the tolerance is 15 % (≈ 3 standard errors of the
  // difference).
  Mean("mutation P=180: mean |d|", std::accumulate(d.begin(), d.end(), 0.0) / n,
       ref["mean_abs"].get<double>(), 0.15);
  Share("mutation P=180: P(|d| > 0.001)", share(0.001), ref["p_above_0.001"].get<double>(), n,
        ref_n);
  Share("mutation P=180: P(|d| > 0.01)", share(0.01), ref["p_above_0.01"].get<double>(), n, ref_n);
  Share("mutation P=180: P(|d| > 0.05)", share(0.05), ref["p_above_0.05"].get<double>(), n, ref_n);
  std::vector<double> dw;
  for (int k = 0; k < 200; ++k) {
    Genome g = ZeroGenome(16, 1, 3, 3);
    std::fill(g.weights.begin(), g.weights.end(), 0.5);
    Mutate(g, 180.0, rng);
    for (double w : g.weights) dw.push_back(std::abs(10 * w * w * w - 1.25));
  }
  const double m = static_cast<double>(dw.size());
  Mean("mutation P=180: mean |ΔW| at g = 0.5", std::accumulate(dw.begin(), dw.end(), 0.0) / m,
       ref["weight_change_at_half_mean"].get<double>(), 0.15);
  Share("mutation P=180: P(|ΔW| > 0.1) at g = 0.5",
        static_cast<double>(std::count_if(dw.begin(), dw.end(), [](double x) { return x > 0.1; })) /
            m,
        ref["weight_change_at_half_p_above_0.1"].get<double>(), m, m);
}

TEST(PennaOperators, GenerationZero) {
  const Json ref = Reference()["generation0"];
  Rng rng(12);
  double density = 0, rule = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const Genome g = RandomInitialGenome(16, 1, 3, 3, 10.0, rng);
    const Phenotype p = MakePhenotype(g);
    int links = 0;
    for (int j = 0; j < p.rows; ++j) {
      for (int i = 0; i < p.targets; ++i) links += p.weight(j, i) != 0.0f;
    }
    density += static_cast<double>(links) / (p.rows * p.targets);
    for (double r : g.rule) rule += std::abs(r) / kRuleGenes;
  }
  Share("generation 0: share of connections", density / n, ref["connection_share"].get<double>(),
        n * 168.0, ref["samples"].get<double>() * 168.0);
  Mean("generation 0: mean |rule gene|", rule / n, ref["mean_abs_rule_gene"].get<double>(), 0.03);
}

TEST(PennaOperators, OffspringTopology) {
  const Json ref = Reference()["topology"];
  GaOptions options;
  Rng rng(13);
  const std::vector<Genome> parents{RandomInitialGenome(16, 1, 3, 3, 10.0, rng)};
  std::map<std::string, double> counts;
  const int n = 40000;
  for (int k = 0; k < n; ++k) {
    const Genome child =
        MakeChild({0, -1, false}, parents, options, DeriveSeed(99, static_cast<uint64_t>(k)));
    char key[32];
    std::snprintf(key, sizeof(key), "%+d,%+d", child.CountType(NeuronType::kStandard) - 4,
                  child.CountType(NeuronType::kModulatory) - 3);
    counts[key] += 1.0 / n;
  }
  for (const auto& [key, share] : ref["delta_std_mod"].items()) {
    Share("offspring: Δ(standard, modulatory) = (" + key + ")", counts[key], share.get<double>(), n,
          ref["samples"].get<double>());
  }
  for (const auto& [key, share] : counts) {
    if (!ref["delta_std_mod"].contains(key)) {
      Share("offspring: Δ(standard, modulatory) = (" + key + ")", share, 0.0, n,
            ref["samples"].get<double>());
    }
  }
}

TEST(PennaOperators, Reproduction) {
  const Json ref = Reference()["reproduction"];
  const int pop = ref["population"].get<int>();
  const int rounds = 3000;
  Rng rng(14);
  std::vector<double> by_rank(static_cast<size_t>(pop));
  double crossovers = 0, children = 0, top10 = 0, elite = 0;
  std::vector<double> fitness(static_cast<size_t>(pop));
  for (int r = 0; r < rounds; ++r) {
    std::iota(fitness.begin(), fitness.end(), 0.0);
    for (int i = pop - 1; i > 0; --i) {
      std::swap(fitness[static_cast<size_t>(i)], fitness[rng.Below(static_cast<uint64_t>(i) + 1)]);
    }
    const Selection s = SelectParents(fitness, 5, true, rng);
    const auto plan = PlanNextGeneration(s, pop, 5, 0.1, rng);
    for (const ChildPlan& c : plan) {
      const int rank = pop - 1 - static_cast<int>(fitness[static_cast<size_t>(c.parent)]);
      by_rank[static_cast<size_t>(rank)] += 1;
      top10 += rank < pop / 10;
      if (c.elite) {
        elite += 1;
      } else {
        children += 1;
        crossovers += c.partner >= 0;
      }
    }
  }
  auto avg = [&](int a, int b) {
    double sum = 0;
    for (int k = a; k < b; ++k) sum += by_rank[static_cast<size_t>(k)];
    return sum / rounds / (b - a);
  };
  const Json& cr = ref["children_of_rank"];
  Mean("reproduction: next-generation members from the best", avg(0, 1), cr["1"].get<double>(),
       0.06);
  Mean("reproduction: ... from each of ranks 2-5", avg(1, 5), cr["2-5"].get<double>(), 0.06);
  Mean("reproduction: ... from each of ranks 6-10", avg(5, 10), cr["6-10"].get<double>(), 0.06);
  Mean("reproduction: ... from each of ranks 11-50", avg(10, 50), cr["11-50"].get<double>(), 0.06);
  Mean("reproduction: ... from each of ranks 51-100", avg(50, 100), cr["51-100"].get<double>(),
       0.1);
  const double ref_rounds = ref["rounds"].get<double>();
  Share("reproduction: crossover share of the children", crossovers / children,
        ref["crossover_share"].get<double>(), children, ref_rounds * pop);
  Share("reproduction: next generation descended from the top 10%", top10 / (rounds * pop),
        ref["share_from_top10"].get<double>(), rounds * pop, ref_rounds * pop);
  Share("reproduction: elite kept unchanged", elite / rounds, ref["elite_kept"].get<double>(),
        rounds, ref_rounds);
}

// Prints the table (after the tests above, which gtest runs in declaration order).
TEST(PennaOperators, ZzPrintTable) {
  std::printf(
      "| statistic | neuromod | reference (dlpbc/penn-a) | tolerance |\n|---|---|---|---|\n");
  for (const Row& r : Table()) {
    std::printf("| %s | %.5g | %.5g | %.2g |\n", r.what.c_str(), r.ours, r.reference, r.tolerance);
  }
}

}  // namespace penna_operators_test
}  // namespace
}  // namespace neuromod::evolution
