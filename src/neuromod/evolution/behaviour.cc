#include "neuromod/evolution/behaviour.h"

#include <iomanip>
#include <sstream>

#include "neuromod/core/error.h"

namespace neuromod::evolution {

BehaviourSummary SummariseBehaviour(const std::vector<Trial>& schedule, int episodes,
                                    const std::vector<std::vector<double>>& rewards,
                                    double goal_threshold) {
  if (rewards.size() != schedule.size()) {
    throw UsageError(internal::Concat("behaviour: rewards of ", rewards.size(),
                                      " trials for a schedule of ", schedule.size()));
  }
  struct Sums {
    int segments = 0, found = 0, exploit_segments = 0;
    double to_goal = 0.0, rewarded = 0.0, exploit = 0.0;
  };
  std::vector<Sums> sums;
  BehaviourSummary out;
  int followed = 0;
  for (size_t t = 0; t < schedule.size(); ++t) {
    const Trial& trial = schedule[t];
    if (static_cast<int>(rewards[t].size()) != episodes) {
      throw UsageError(internal::Concat("behaviour: trial ", t, " has ", rewards[t].size(),
                                        " episodes; expected ", episodes));
    }
    const size_t tasks = trial.switches.size() + 1;
    if (sums.size() < tasks) sums.resize(tasks);
    for (size_t k = 0; k < tasks; ++k) {
      const int begin = k == 0 ? 0 : trial.switches[k - 1];
      const int end = k + 1 < tasks ? trial.switches[k] : episodes;
      if (begin >= end) continue;
      Sums& s = sums[k];
      ++s.segments;
      int first = -1, hits = 0, hits_after = 0;
      for (int e = begin; e < end; ++e) {
        const bool hit = rewards[t][static_cast<size_t>(e)] > goal_threshold;
        hits += hit ? 1 : 0;
        if (hit && first < 0) {
          first = e;
        } else if (hit) {
          ++hits_after;
        }
      }
      s.rewarded += static_cast<double>(hits) / (end - begin);
      if (first >= 0) {
        ++s.found;
        s.to_goal += first - begin + 1;
        if (first + 1 < end) {
          ++s.exploit_segments;
          s.exploit += static_cast<double>(hits_after) / (end - first - 1);
        }
      }
      if (k > 0) {
        ++out.switches;
        followed += first >= 0 ? 1 : 0;
      }
    }
  }
  for (const Sums& s : sums) {
    TaskBehaviour b;
    b.segments = s.segments;
    if (s.segments > 0) {
      b.found_share = static_cast<double>(s.found) / s.segments;
      b.rewarded_share = s.rewarded / s.segments;
    }
    if (s.found > 0) b.episodes_to_goal = s.to_goal / s.found;
    if (s.exploit_segments > 0) b.exploit_share = s.exploit / s.exploit_segments;
    out.tasks.push_back(b);
  }
  if (out.switches > 0) out.switches_followed = static_cast<double>(followed) / out.switches;
  return out;
}

std::string BehaviourTable(const BehaviourSummary& summary) {
  std::ostringstream md;
  md << std::fixed << std::setprecision(3);
  md << "| task | segments | goal found | episodes to the goal | rewarded share | rewarded after "
        "finding |\n|---|---|---|---|---|---|\n";
  for (size_t k = 0; k < summary.tasks.size(); ++k) {
    const TaskBehaviour& b = summary.tasks[k];
    md << "| " << k + 1 << " | " << b.segments << " | " << b.found_share << " | "
       << std::setprecision(2) << b.episodes_to_goal << std::setprecision(3) << " | "
       << b.rewarded_share << " | " << b.exploit_share << " |\n";
  }
  return md.str();
}

}  // namespace neuromod::evolution
