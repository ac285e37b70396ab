// The trial schedule of PENN-A's fitness evaluation (thesis §3.3, §3.5; reference dlpbc/penn-a
// 1f11e03, `train_ctgraph.py` and `train_mcaltenv.py`), and the optimal fitness under it.
//
// A trial has `episodes` episodes and `tasks` goals; the goal changes before the episode whose
// index equals a switch point. Each goal is uniform over the goals other than the previous one.
// Switch points, per trial:
//  - kCtGraph (one switch): m = 15 if episodes >= 20 else 2; uniform in
//    [int(e/2 − m), int(e/2 + m + 1)) — 35..65 for 100 episodes;
//  - kSegments (k = 1..tasks−1, the Minecraft rule): seg = int(e/tasks), m = 2/5/10/15 for
//    seg < 10/20/30/≥30; switch k uniform in [k·seg − m, k·seg + m].
// The schedule is redrawn every generation and shared by the whole population.
//
// Optimal fitness (docs/penna.md): an ideal agent that knows the task structure but not the
// goal searches the candidate goals systematically (each failed search episode rules one out,
// reward 0, no crash), then exploits. In the first task the goal is uniform over the G goals:
// found in episode k ~ U{1..G}. After a switch the agent only learns of it by failing once at
// the old goal, then searches the G − 1 others. With a segment of n episodes, the expected
// reward of the first segment is Σ_{i=1..n} min(i, G)/G, of a later one Σ_{i=1..n−1}
// min(i, G−1)/(G−1), times the goal reward. When every search fits its segment this is
// n − (G−1)/2 and n − G/2: d2 (G = 4, 100 episodes, 1 switch) 96.5; d3 (G = 8) 92.5; T-maze
// (G = 4, 50 episodes, 2 switches) 44.5.
#ifndef NEUROMOD_EVOLUTION_SCHEDULE_H_
#define NEUROMOD_EVOLUTION_SCHEDULE_H_

#include <string>
#include <vector>

#include "neuromod/core/rng.h"

namespace neuromod::evolution {

enum class SwitchRule { kCtGraph, kSegments };

struct ScheduleOptions {
  int trials = 4;
  int episodes = 100;
  int tasks = 2;
  int num_goals = 4;
  SwitchRule rule = SwitchRule::kCtGraph;
};

struct Trial {
  std::vector<int> goals;     // tasks entries
  std::vector<int> switches;  // tasks − 1 episode indices, increasing
};

void ValidateScheduleOptions(const ScheduleOptions& options);
// Inclusive [lo, hi] range of switch k (0-based) under `options`.
std::pair<int, int> SwitchRange(const ScheduleOptions& options, int k);
std::vector<Trial> DrawSchedule(const ScheduleOptions& options, Rng& rng);

// Expected summed reward of the ideal agent over one trial (goal reward `reward`).
double OptimalTrialReward(const Trial& trial, int episodes, int num_goals, double reward = 1.0);
// Mean of OptimalTrialReward over the trials: the optimum of the fitness.
double OptimalFitness(const std::vector<Trial>& schedule, int episodes, int num_goals,
                      double reward = 1.0);

}  // namespace neuromod::evolution

#endif  // NEUROMOD_EVOLUTION_SCHEDULE_H_
