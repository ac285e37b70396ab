#include "neuromod/evolution/schedule.h"

#include <algorithm>

#include "neuromod/core/error.h"

namespace neuromod::evolution {

void ValidateScheduleOptions(const ScheduleOptions& o) {
  using internal::Concat;
  if (o.trials < 1) throw UsageError(Concat("schedule: trials ", o.trials, " must be >= 1"));
  if (o.episodes < 1) throw UsageError(Concat("schedule: episodes ", o.episodes, " must be >= 1"));
  if (o.tasks < 1) throw UsageError(Concat("schedule: tasks ", o.tasks, " must be >= 1"));
  if (o.num_goals < 2 && o.tasks > 1) {
    throw UsageError(Concat("schedule: ", o.tasks, " tasks need at least 2 goals"));
  }
  if (o.rule == SwitchRule::kCtGraph && o.tasks > 2) {
    throw UsageError(Concat("schedule: the CT-graph switch rule has one switch; ", o.tasks,
                            " tasks need the segment rule"));
  }
  // Switch ranges must lie in [0, episodes] (a switch at 0 or at `episodes`, possible for short
  // trials under the CT-graph rule as in the reference, skips a task) and must not overlap.
  int previous = -1;
  for (int k = 0; k + 1 < o.tasks; ++k) {
    const auto [lo, hi] = SwitchRange(o, k);
    if (lo <= previous || lo < 0 || hi > o.episodes || lo > hi) {
      throw UsageError(Concat("schedule: ", o.episodes, " episodes are too few for ", o.tasks,
                              " tasks (switch ", k + 1, " would fall in [", lo, ", ", hi, "])"));
    }
    previous = hi;
  }
}

std::pair<int, int> SwitchRange(const ScheduleOptions& o, int k) {
  if (o.rule == SwitchRule::kCtGraph) {
    const int m = o.episodes >= 20 ? 15 : 2;
    const double half = o.episodes / 2.0;
    return {static_cast<int>(half - m), static_cast<int>(half + m + 1) - 1};
  }
  const int segment = o.episodes / o.tasks;
  const int m = segment < 10 ? 2 : (segment < 20 ? 5 : (segment < 30 ? 10 : 15));
  const int centre = (k + 1) * segment;
  return {centre - m, centre + m};
}

std::vector<Trial> DrawSchedule(const ScheduleOptions& o, Rng& rng) {
  std::vector<Trial> schedule(static_cast<size_t>(o.trials));
  // Switch points first (one array per switch, as the reference draws them), then goals.
  for (int k = 0; k + 1 < o.tasks; ++k) {
    const auto [lo, hi] = SwitchRange(o, k);
    for (auto& trial : schedule) trial.switches.push_back(static_cast<int>(rng.Between(lo, hi)));
  }
  for (auto& trial : schedule) {
    int goal = -1;
    for (int t = 0; t < o.tasks; ++t) {
      if (goal < 0) {
        goal = static_cast<int>(rng.Below(static_cast<uint64_t>(o.num_goals)));
      } else {
        // Uniform over the other goals.
        int other = static_cast<int>(rng.Below(static_cast<uint64_t>(o.num_goals - 1)));
        goal = other >= goal ? other + 1 : other;
      }
      trial.goals.push_back(goal);
    }
  }
  return schedule;
}

namespace {
// Σ_{i=1..n} min(i, c)/c: expected successes of a systematic search over c equally likely
// candidates followed by exploitation, in n episodes.
double SearchThenExploit(int n, int c) {
  double total = 0.0;
  for (int i = 1; i <= n; ++i) total += static_cast<double>(std::min(i, c)) / c;
  return total;
}
}  // namespace

double OptimalTrialReward(const Trial& trial, int episodes, int num_goals, double reward) {
  double total = 0.0;
  int begin = 0;
  bool first = true;
  for (size_t t = 0; t <= trial.switches.size(); ++t) {
    const int end = t < trial.switches.size() ? trial.switches[t] : episodes;
    const int n = end - begin;
    begin = end;
    if (n <= 0) continue;  // a task skipped by a switch at its first episode
    // The first task: search over every goal; later: one failed visit of the old goal first.
    total += first ? SearchThenExploit(n, num_goals) : SearchThenExploit(n - 1, num_goals - 1);
    first = false;
  }
  return reward * total;
}

double OptimalFitness(const std::vector<Trial>& schedule, int episodes, int num_goals,
                      double reward) {
  if (schedule.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& trial : schedule) sum += OptimalTrialReward(trial, episodes, num_goals, reward);
  return sum / static_cast<double>(schedule.size());
}

}  // namespace neuromod::evolution
