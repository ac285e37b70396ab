#!/usr/bin/env python3
"""Statistics of PENN-A's genetic operators, measured with the authors' code.

Runs dlpbc/penn-a 1f11e03 (`core/agent.py` Agent: mutate, _apply_genetic_operators via
clone_with_mutate, crossover; `core/evolution.py` Evolution.selection /
produce_next_generation) many times and writes the outcome frequencies that neuromod's
operators must reproduce (evolution/penna_operators_test.cc compares them within sampling
error and prints the table of docs/penna.md). The two implementations draw from different
random streams (numpy's global MT19937 there), so only distributions are comparable.

Measured:
  - mutation steps d (P = 180, every gene of a zero genome): mean |d|, P(|d| > 0.001 / 0.01 /
    0.05), and the phenotype change of an existing weight (W = 10 g^3 at g = 0.5);
  - generation 0 (zero genome + P = 10): share of connections with |W| >= 0.1, mean |rule gene|;
  - offspring of a 3 + 3 parent (clone_with_mutate): distribution of the change in standard and
    modulatory neuron counts (insert p 0.04 of a type 50/50, duplicate p 0.02, delete p 0.06);
  - reproduction (selection + produce_next_generation, population 100, fitness = a random
    permutation of 0..99 each time): children per parent by fitness rank, crossover share,
    share of the next generation descended from the top 10 %.

Usage: /usr/bin/python3 tools/golden/penna_operators.py --penna-a /tmp/penn-a \
           --out src/neuromod/evolution/testdata/penna_operators.json
"""
import argparse
import json
import os
import sys


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--penna-a", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    shims = os.path.join(os.path.dirname(os.path.abspath(__file__)), "penna_shims")
    sys.path[:0] = [shims, os.path.abspath(args.penna_a)]
    import numpy as np
    from core.agent import Agent
    from core.evolution import Evolution

    np.random.seed(args.seed)
    agent_args = {"n_input_neurons": 16, "n_output_neurons": 1,
                  "other_neurons_info": {Agent.STANDARD_NEURON: 3, Agent.MODULATORY_NEURON: 3},
                  "bias": True, "plasticity": True, "refresh_rate": 5, "noise": 0.001}
    out = {"source": "dlpbc/penn-a 1f11e03 (core/agent.py, core/evolution.py), "
                     "tools/golden/penna_operators.py"}

    # Mutation steps.
    base = Agent(**agent_args)
    steps = []
    for _ in range(400):
        base.nn_genome[:] = 0.
        base.mutate(Agent.PRECISION_PARAM)
        steps.append(base.nn_genome.ravel().copy())
    d = np.abs(np.concatenate(steps))
    base.nn_genome[:] = 0.5
    changes = []
    for _ in range(200):
        base.nn_genome[:] = 0.5
        base.mutate(Agent.PRECISION_PARAM)
        changes.append(np.abs(10. * base.nn_genome.ravel() ** 3 - 10. * 0.5 ** 3))
    dw = np.concatenate(changes)
    out["mutation"] = {"samples": int(d.size), "mean_abs": float(d.mean()),
                       "p_above_0.001": float((d > 0.001).mean()),
                       "p_above_0.01": float((d > 0.01).mean()),
                       "p_above_0.05": float((d > 0.05).mean()),
                       "weight_change_at_half_mean": float(dw.mean()),
                       "weight_change_at_half_p_above_0.1": float((dw > 0.1).mean())}

    # Generation 0.
    density, rule = [], []
    for _ in range(2000):
        a = Agent(**agent_args)
        density.append(float((a.nn_phenotype != 0).mean()))
        rule.append(float(np.abs(a.update_rule_genome).mean()))
    out["generation0"] = {"samples": len(density), "connection_share": float(np.mean(density)),
                          "mean_abs_rule_gene": float(np.mean(rule))}

    # Topology changes of offspring of a 3 + 3 parent.
    parent = Agent(**agent_args)
    counts = {}
    n = 40000
    for _ in range(n):
        child = parent.clone_with_mutate(deepcopy=True)
        std = int(child.other_neurons_info[Agent.STANDARD_NEURON]) - 3
        mod = int(child.other_neurons_info[Agent.MODULATORY_NEURON]) - 3
        key = "%+d,%+d" % (std, mod)
        counts[key] = counts.get(key, 0) + 1
    out["topology"] = {"samples": n, "delta_std_mod": {k: v / n for k, v in sorted(counts.items())}}

    # Reproduction.
    pop = 100
    evo = Evolution(Agent, agent_args, pop)
    record = []
    orig_clone, orig_cross = Agent.clone_with_mutate, Agent.crossover

    def Clone(self, deepcopy=True):
        record.append((id(self), None))
        return orig_clone(self, deepcopy)

    def Cross(self, other):
        record.append((id(self), id(other)))
        return orig_cross(self, other)

    Agent.clone_with_mutate, Agent.crossover = Clone, Cross
    rounds = 300
    by_rank = np.zeros(pop)
    crossovers = children = from_top10 = elite_kept = 0
    for _ in range(rounds):
        fitness = np.random.permutation(pop).astype(float)
        for a, f in zip(evo.population, fitness):
            a.set_reward(f)
        rank_of = {id(a): pop - 1 - int(f) for a, f in zip(evo.population, fitness)}  # 0 = best
        best = evo.population[int(np.argmax(fitness))]
        record.clear()
        evo.selection()
        evo.produce_next_generation()
        kept_elite = any(a is best for a in evo.population)
        # Children beyond the population size are built and then cut off: count the kept ones.
        for parent_id, partner in record[:pop - int(kept_elite)]:
            by_rank[rank_of[parent_id]] += 1
            children += 1
            crossovers += partner is not None
            from_top10 += rank_of[parent_id] < pop // 10
        if kept_elite:
            elite_kept += 1
            by_rank[0] += 1
            from_top10 += 1
    Agent.clone_with_mutate, Agent.crossover = orig_clone, orig_cross
    per_rank = by_rank / rounds
    out["reproduction"] = {
        "population": pop, "rounds": rounds,
        "children_of_rank": {"1": float(per_rank[0]), "2-5": float(per_rank[1:5].mean()),
                             "6-10": float(per_rank[5:10].mean()),
                             "11-50": float(per_rank[10:50].mean()),
                             "51-100": float(per_rank[50:].mean())},
        "crossover_share": crossovers / children,
        "share_from_top10": from_top10 / (rounds * pop),
        "elite_kept": elite_kept / rounds}
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
