// Meta-RL task distributions of thesis Ch. 4 (§4.5.1, §4.6.1), as the reference samples them
// (dlpbc/nm-metarl e90252a; cavia 91f093a):
//  - 2D navigation (`envs/navigation.py: sample_tasks`): goals drawn uniformly from
//    [goal_low, goal_high]² (U[−0.5, 0.5]²); success (for the meta-test success rate, which the
//    thesis reports only as return for this benchmark) = the episode terminated at the goal.
//  - CT-graph (`envs/ctgraph.py`): every goal leaf `itertools.product(range(B), repeat=D)` is a
//    task, drawn uniformly with replacement (`np.random.randint`); train and test share the pool;
//    success = return > 0 (only the goal leaf pays; the reference computes no success rate).
//  - Half-Cheetah (`envs/mujoco/half_cheetah.py: sample_tasks`, §4.6.1 "Half-Cheetah"; built with
//    MuJoCo only): direction 2·Bernoulli(0.5) − 1 or target velocity U[0, 2]; success (not in the
//    reference) = return > 0 for directions, none for velocities.
// Draws come from the caller's seeded Rng (the reference uses the environment's and numpy's
// global generators), so task sequences differ from the reference's while the distribution is
// the same.
#ifndef NEUROMOD_SYSTEMS_METARL_TASKS_H_
#define NEUROMOD_SYSTEMS_METARL_TASKS_H_

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "neuromod/core/rng.h"
#include "neuromod/env/environment.h"

namespace neuromod::metarl {

// One task: the parameters an environment copy is set to (nav2d: goal x, y; CT-graph: leaf).
struct MetaTask {
  std::vector<double> values;
  bool operator==(const MetaTask&) const = default;
};

class TaskFamily {
 public:
  virtual ~TaskFamily() = default;
  virtual std::string name() const = 0;
  virtual std::vector<MetaTask> Sample(int64_t count, Rng& rng) const = 0;
  // Sets `env` (an instance of the family's environment) to `task`.
  virtual void Apply(const MetaTask& task, env::Environment& env) const = 0;
  virtual bool Success(double episode_return, bool terminated) const = 0;
  // Distinct tasks in a fixed order for the representation analysis: CT-graph every leaf;
  // navigation `count` goals drawn from rng.
  virtual std::vector<MetaTask> AnalysisTasks(int64_t count, Rng& rng) const = 0;
  virtual nlohmann::json ToJson(const MetaTask& task) const = 0;
};

// The family of environment `env` (nav2d, ctgraph, cheetah-dir/-vel; UsageError otherwise).
std::unique_ptr<TaskFamily> MakeTaskFamily(const env::Environment& env);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_TASKS_H_
