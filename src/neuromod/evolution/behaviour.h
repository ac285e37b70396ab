// Goal-switching behaviour of an evaluated PENN-A controller (thesis §3.3, Fig. 3.1: explore,
// exploit, re-explore after the task changes, exploit again; §3.5.2, Fig. 3.9). From the reward
// of every episode of a schedule's trials, the summary says per task of a trial (task 0 = before
// the first switch) how often the controller found the task's goal at all, how many episodes it
// needed, and which share of the task's episodes it was rewarded in. A controller that switches
// goals finds the goal of every task; one that always takes the same path is rewarded only in
// the tasks whose goal happens to be its end (about 1 / G of the first tasks and 1 / (G − 1) of
// the later ones with G goals).
#ifndef NEUROMOD_EVOLUTION_BEHAVIOUR_H_
#define NEUROMOD_EVOLUTION_BEHAVIOUR_H_

#include <string>
#include <vector>

#include "neuromod/evolution/schedule.h"

namespace neuromod::evolution {

struct TaskBehaviour {
  int segments = 0;               // trials that have this task
  double found_share = 0.0;       // share of segments with at least one rewarded episode
  double episodes_to_goal = 0.0;  // mean over found segments: episodes up to the first reward
  double rewarded_share = 0.0;    // mean over segments: rewarded episodes / segment length
  double exploit_share = 0.0;     // mean over found segments: rewarded share after the first
                                  // reward (1 = never lost the goal again)
};

struct BehaviourSummary {
  std::vector<TaskBehaviour> tasks;  // one per task index
  // Switches after which the controller found the new goal within the segment, over all
  // switches: the "goal switching" of Fig. 3.1 (1 = always re-found the goal).
  double switches_followed = 0.0;
  int switches = 0;
};

// `rewards[t][e]` is the summed reward of episode e of trial t; an episode counts as rewarded
// when its reward exceeds `goal_threshold` (the goal reward is 1 and a crash −0.4 in the
// shipped environments, so 0.5). Throws UsageError when the shapes disagree.
BehaviourSummary SummariseBehaviour(const std::vector<Trial>& schedule, int episodes,
                                    const std::vector<std::vector<double>>& rewards,
                                    double goal_threshold = 0.5);

// Markdown table: one row per task index.
std::string BehaviourTable(const BehaviourSummary& summary);

}  // namespace neuromod::evolution

#endif  // NEUROMOD_EVOLUTION_BEHAVIOUR_H_
