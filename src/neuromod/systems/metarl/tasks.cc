#include "neuromod/systems/metarl/tasks.h"

#include <sstream>

#include "neuromod/core/error.h"
#include "neuromod/envs/ctgraph/ctgraph.h"
#include "neuromod/envs/nav2d/nav2d.h"
#ifdef NEUROMOD_WITH_MUJOCO
#include "neuromod/envs/mujoco/half_cheetah.h"
#endif

namespace neuromod::metarl {
namespace {

#ifdef NEUROMOD_WITH_MUJOCO
constexpr bool kCheetahBuilt = true;
#else
constexpr bool kCheetahBuilt = false;
#endif

class NavigationTasks : public TaskFamily {
 public:
  NavigationTasks(double low, double high) : low_(low), high_(high) {}
  std::string name() const override {
    return "nav2d goals U[" + Str(low_) + ", " + Str(high_) + "]²";
  }
  std::vector<MetaTask> Sample(int64_t count, Rng& rng) const override {
    std::vector<MetaTask> tasks(static_cast<size_t>(count));
    for (auto& t : tasks) {
      const double x = rng.Uniform(low_, high_);
      t.values = {x, rng.Uniform(low_, high_)};
    }
    return tasks;
  }
  void Apply(const MetaTask& task, env::Environment& env) const override {
    auto* nav = dynamic_cast<envs::nav2d::Nav2d*>(&env);
    NEUROMOD_CHECK(nav != nullptr && task.values.size() == 2, "navigation task on ", env.name());
    nav->SetGoal(task.values[0], task.values[1]);
  }
  bool Success(double, bool terminated) const override { return terminated; }
  std::vector<MetaTask> AnalysisTasks(int64_t count, Rng& rng) const override {
    return Sample(count, rng);
  }
  nlohmann::json ToJson(const MetaTask& task) const override { return {{"goal", task.values}}; }

 private:
  static std::string Str(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }
  double low_, high_;
};

class GraphTasks : public TaskFamily {
 public:
  explicit GraphTasks(int64_t leaves) : leaves_(leaves) {}
  std::string name() const override { return "ctgraph leaves 0.." + std::to_string(leaves_ - 1); }
  std::vector<MetaTask> Sample(int64_t count, Rng& rng) const override {
    std::vector<MetaTask> tasks(static_cast<size_t>(count));
    for (auto& t : tasks)
      t.values = {static_cast<double>(rng.Below(static_cast<uint64_t>(leaves_)))};
    return tasks;
  }
  void Apply(const MetaTask& task, env::Environment& env) const override {
    auto* graph = dynamic_cast<envs::ctgraph::CTGraph*>(&env);
    NEUROMOD_CHECK(graph != nullptr && task.values.size() == 1, "graph task on ", env.name());
    graph->SetGoal(static_cast<int64_t>(task.values[0]));
  }
  bool Success(double episode_return, bool) const override { return episode_return > 0.0; }
  std::vector<MetaTask> AnalysisTasks(int64_t, Rng&) const override {
    std::vector<MetaTask> tasks;
    for (int64_t leaf = 0; leaf < leaves_; ++leaf) tasks.push_back({{static_cast<double>(leaf)}});
    return tasks;
  }
  nlohmann::json ToJson(const MetaTask& task) const override {
    return {{"leaf", static_cast<int64_t>(task.values[0])}};
  }

 private:
  int64_t leaves_;
};

#ifdef NEUROMOD_WITH_MUJOCO
// CAVIA's Half-Cheetah tasks (cavia 91f093a `rl/envs/mujoco/half_cheetah.py: sample_tasks`):
// direction 2·Bernoulli(0.5) − 1, or target velocity U[velocity_low, velocity_high] (U[0, 2]).
class CheetahTasks : public TaskFamily {
 public:
  using Env = envs::mujoco::HalfCheetahEnv;
  explicit CheetahTasks(const Env& env) : task_(env.task()), options_(env.options()) {}
  std::string name() const override {
    if (direction()) return "cheetah-dir directions ±1";
    std::ostringstream s;
    s << "cheetah-vel target velocities U[" << options_.velocity_low << ", "
      << options_.velocity_high << "]";
    return s.str();
  }
  std::vector<MetaTask> Sample(int64_t count, Rng& rng) const override {
    std::vector<MetaTask> tasks(static_cast<size_t>(count));
    for (auto& t : tasks) t.values = {envs::mujoco::SampleCaviaCheetahTask(task_, options_, rng)};
    return tasks;
  }
  void Apply(const MetaTask& task, env::Environment& env) const override {
    auto* cheetah = dynamic_cast<Env*>(&env);
    NEUROMOD_CHECK(cheetah != nullptr && cheetah->task() == task_ && task.values.size() == 1,
                   "half-cheetah task on ", env.name());
    cheetah->SetTask(task.values[0]);
  }
  // The reference defines no success for Half-Cheetah; for the report's success column a
  // direction task counts as solved when the return is positive (net progress in the task's
  // direction after the control cost); velocity tasks have no success criterion (always 0).
  bool Success(double episode_return, bool) const override {
    return direction() && episode_return > 0.0;
  }
  // Directions: both, backwards first. Velocities: `count` targets drawn from the distribution.
  std::vector<MetaTask> AnalysisTasks(int64_t count, Rng& rng) const override {
    if (direction()) return {{{-1.0}}, {{1.0}}};
    return Sample(count, rng);
  }
  nlohmann::json ToJson(const MetaTask& task) const override {
    return {{direction() ? "direction" : "velocity", task.values[0]}};
  }

 private:
  bool direction() const { return task_ == envs::mujoco::CheetahTask::kDirection; }
  envs::mujoco::CheetahTask task_;
  envs::mujoco::CheetahOptions options_;
};
#endif

}  // namespace

std::unique_ptr<TaskFamily> MakeTaskFamily(const env::Environment& env) {
  if (const auto* nav = dynamic_cast<const envs::nav2d::Nav2d*>(&env)) {
    const auto d = nav->Describe();
    const auto range = d.at("goal_range").get<std::vector<double>>();
    return std::make_unique<NavigationTasks>(range[0], range[1]);
  }
  if (const auto* graph = dynamic_cast<const envs::ctgraph::CTGraph*>(&env)) {
    return std::make_unique<GraphTasks>(graph->num_leaves());
  }
#ifdef NEUROMOD_WITH_MUJOCO
  if (const auto* cheetah = dynamic_cast<const envs::mujoco::HalfCheetahEnv*>(&env)) {
    if (cheetah->options().task_set != "cavia" || cheetah->options().task_index >= 0) {
      throw UsageError(internal::Concat(
          "meta-RL on ", env.name(),
          " samples CAVIA's task distribution: its env_config needs task_set 'cavia' and no "
          "task_index (got task_set '",
          cheetah->options().task_set, "', task_index ", cheetah->options().task_index, ")"));
    }
    return std::make_unique<CheetahTasks>(*cheetah);
  }
#endif
  throw UsageError(internal::Concat("meta-RL has no task distribution for environment '",
                                    env.name(), "'; supported: nav2d, ctgraph",
                                    kCheetahBuilt ? ", cheetah-dir, cheetah-vel" : ""));
}

}  // namespace neuromod::metarl
