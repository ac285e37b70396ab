#include "neuromod/lifelong/curriculum_run.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include "neuromod/core/config_io.h"
#include "neuromod/core/files.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/registry.h"
#include "neuromod/experiment/interrupt.h"
#include "neuromod/experiment/run_checkpoint.h"
#include "neuromod/experiment/run_directory.h"
#include "neuromod/lifelong/agent.h"
#include "neuromod/lifelong/curriculum_summary.h"

namespace neuromod::lifelong {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using experiment::RunStatus;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::unique_ptr<env::VectorEnv> MakeVector(const TaskSpec& task, int copies) {
  std::vector<std::unique_ptr<env::Environment>> envs;
  for (int i = 0; i < copies; ++i) envs.push_back(env::MakeEnvironment(task.env, task.env_config));
  return std::make_unique<env::VectorEnv>(std::move(envs));
}

// The first line of an exception's text (LibTorch errors append a backtrace).
std::string FirstLine(const std::exception& e) {
  std::string s = e.what();
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

class CurriculumRun {
 public:
  explicit CurriculumRun(const RunSpec& spec)
      : spec_(spec),
        o_(*spec.options),
        tasks_(*spec.tasks),
        ste_(IsSingleTaskExpert(spec.method)),
        checkpoint_(spec.dir) {
    for (const auto& t : tasks_) task_names_.push_back(t.name);
    auto probe = env::MakeEnvironment(tasks_[0].env, tasks_[0].env_config);
    context_.observation_space = probe->observation_space();
    context_.action_space = probe->action_space();
    context_.num_tasks = static_cast<int>(tasks_.size());
    context_.label_dim = o_.label_dim;
    context_.threads = std::max(1, spec.threads);
    for (const auto& t : tasks_) {
      auto e = env::MakeEnvironment(t.env, t.env_config);
      if (!(e->observation_space() == context_.observation_space) ||
          !(e->action_space() == context_.action_space)) {
        throw ConfigError("config key 'tasks': task '" + t.name +
                          "' has a different observation or action space from task '" +
                          tasks_[0].name + "'; a curriculum's tasks must share them");
      }
    }
  }

  RunOutcome Execute() {
    fs::create_directories(spec_.dir);
    if (spec_.eval_only) return EvaluateOnly();
    const std::string summary_path = spec_.dir + "/summary.json";
    if (spec_.resume && FileExists(summary_path)) {
      RunOutcome done;
      done.status = RunStatus::kCompleted;
      done.summary = CurriculumSummary::Read(summary_path).ToJson();  // validated
      done.eval_rows = ReadEvalCsv(spec_.dir + "/eval.csv", nullptr);
      return done;
    }
    if (spec_.resume) experiment::RemoveStaleTemporaries(spec_.dir);
    WriteRunConfig();
    start_ = Clock::now();
    std::unique_ptr<env::VectorEnv> envs;
    bool mid_task = false;
    if (spec_.resume) mid_task = LoadCheckpoint(&envs);

    for (; task_ < static_cast<int>(tasks_.size()); ++task_) {
      const TaskSpec& task = tasks_[static_cast<size_t>(task_)];
      if (!mid_task) {
        if (ste_ || agent_ == nullptr) agent_ = NewAgent();
        statistic_names_ = agent_->StatisticNames();
        agent_->BeginTask(TrainingTaskId());
        if (task_ == o_.analysis_task && !ste_) RecordActionProbabilities(task);
        envs = MakeVector(task, o_.num_workers);
        envs->Reset(DeriveSeed(spec_.seed, static_cast<uint64_t>(task_)));
        iteration_in_task_ = 0;
      }
      mid_task = false;
      const int64_t task_end = o_.steps_per_task * (task_ + 1);
      while (total_steps_ < task_end) {
        IterationStats stats;
        try {
          stats = agent_->TrainIteration(*envs);
        } catch (const RuntimeFailure& e) {
          return Fail(e.what(), "iteration " + std::to_string(global_iteration_ + 1));
        }
        Record(stats);
        if (spec_.steps_done) spec_.steps_done->fetch_add(stats.env_steps);
        if (global_iteration_ % o_.eval_interval == 0) EvaluateAll();
        const bool task_over = total_steps_ >= task_end;
        if (!task_over && o_.checkpoint_interval > 0 &&
            global_iteration_ % o_.checkpoint_interval == 0) {
          SaveCheckpoint(task_, envs.get());
        }
        if (spec_.stop_after_iterations > 0 && global_iteration_ >= spec_.stop_after_iterations) {
          RunOutcome killed;
          killed.error = "stopped after " + std::to_string(global_iteration_) + " iterations";
          return killed;
        }
        if (!task_over && experiment::StopRequested()) {
          SaveCheckpoint(task_, envs.get());
          return Interrupted();
        }
      }
      try {
        const auto t0 = Clock::now();
        agent_->EndTask();
        seconds_task_end_ += Since(t0);
      } catch (const RuntimeFailure& e) {
        return Fail(e.what(), "end of task " + std::to_string(task_));
      }
      SaveCheckpoint(task_ + 1, nullptr);
      if (experiment::StopRequested() && task_ + 1 < static_cast<int>(tasks_.size())) {
        ++task_;
        return Interrupted();
      }
    }
    RunOutcome outcome;
    outcome.summary = Finish();
    outcome.eval_rows = eval_rows_;
    outcome.status = RunStatus::kCompleted;
    return outcome;
  }

 private:
  TaskId TrainingTaskId() const { return TaskIdFor(task_); }
  TaskId TaskIdFor(int j) const {
    return TaskId{ste_ ? 0 : j, tasks_[static_cast<size_t>(j)].label};
  }

  std::string CheckpointNote() const {
    if (last_checkpoint_iteration_ < 0) {
      return "no checkpoint was written before it (they are written at task ends and every "
             "checkpoint_interval iterations)";
    }
    return "the last good checkpoint (task " + std::to_string(last_checkpoint_task_) +
           ", iteration " + std::to_string(last_checkpoint_iteration_) + ") is kept in " +
           checkpoint_.path();
  }

  RunOutcome Fail(const std::string& what, const std::string& where) {
    RunOutcome outcome;
    outcome.status = RunStatus::kFailed;
    outcome.error =
        what + " (task " + std::to_string(task_) + ", " + where + "); " + CheckpointNote();
    FlushLogs();
    return outcome;
  }

  RunOutcome Interrupted() {
    RunOutcome outcome;
    outcome.status = RunStatus::kInterrupted;
    outcome.error = "stopped at task " + std::to_string(task_) + ", iteration " +
                    std::to_string(global_iteration_) + "; checkpoint in " + checkpoint_.path();
    return outcome;
  }

  // Fig. 5.8: the policy a new task starts from, along that task's optimal trajectory.
  void RecordActionProbabilities(const TaskSpec& task) {
    auto e = env::MakeEnvironment(task.env, task.env_config);
    const Json described = e->Describe();
    if (!described.contains("optimal_actions")) return;
    agent_->SelectTask(TrainingTaskId());
    std::vector<std::byte> obs(e->observation_space().bytes());
    e->Reset(DeriveSeed(spec_.seed, 0xA11A), obs);
    Json steps = Json::array();
    std::string state = "home";
    int t = 0;
    for (const auto& a : described["optimal_actions"]) {
      const auto probs = agent_->ActionProbabilities(obs);
      steps.push_back(
          {{"t", t++}, {"state", state}, {"optimal_action", a}, {"probabilities", probs}});
      const auto r = e->Step(env::Action::Discrete(a.get<int64_t>()), obs);
      state = std::string(e->state_name());
      if (r.done()) break;
    }
    const Json out = {
        {"task", task_}, {"task_name", task.name}, {"method", spec_.method}, {"steps", steps}};
    WriteFileAtomic(spec_.dir + "/action_probabilities.json", out.dump(1) + "\n");
  }

  std::unique_ptr<Agent> NewAgent() {
    AgentContext c = context_;
    // A single-task expert is a fresh learner per task, seeded per task.
    c.seed = ste_ ? DeriveSeed(spec_.seed, 1000 + static_cast<uint64_t>(task_)) : spec_.seed;
    if (ste_) c.num_tasks = 1;
    return MethodRegistry::Global().Get(spec_.method, "method").factory(spec_.method_config, c);
  }

  void Record(const IterationStats& stats) {
    total_steps_ += stats.env_steps;
    ++global_iteration_;
    ++iteration_in_task_;
    seconds_env_ += stats.seconds_env;
    seconds_inference_ += stats.seconds_inference;
    seconds_update_ += stats.seconds_update;
    TrainRow row;
    row.task = task_;
    row.iteration = global_iteration_;
    row.env_steps = total_steps_;
    row.episodes = static_cast<int>(stats.episode_returns.size());
    double sum = 0;
    for (double r : stats.episode_returns) sum += r;
    row.mean_return =
        row.episodes > 0 ? sum / row.episodes : std::numeric_limits<double>::quiet_NaN();
    row.values = stats.values;
    train_rows_.push_back(std::move(row));
  }

  // Mean greedy return of `eval_episodes` episodes of task j under the current parameters.
  double EvaluateTask(int j) {
    auto& envs = EvalEnvs(j);
    agent_->SelectTask(TaskIdFor(j));
    envs.Reset(DeriveSeed(DeriveSeed(spec_.seed, 0xE7A1),
                          static_cast<uint64_t>(eval_count_) * 4096 + static_cast<uint64_t>(j)));
    const int n = envs.num_envs();
    std::vector<double> returns(static_cast<size_t>(n), 0.0);
    std::vector<uint8_t> done(static_cast<size_t>(n), 0);
    // Discrete: one index per copy; Box: numel() floats per copy (continuous methods).
    const env::Space& action_space = envs.single_action_space();
    std::vector<int64_t> actions(action_space.is_discrete() ? static_cast<size_t>(n) : 0, 0);
    std::vector<float> box(
        action_space.is_discrete() ? 0 : static_cast<size_t>(n * action_space.numel()), 0.0f);
    const env::ActionBatch batch{actions, box};
    int remaining = n;
    for (int t = 0; t < o_.eval_max_episode_steps && remaining > 0; ++t) {
      agent_->Act(envs.observations(), n, env::ActMode::kGreedy, batch);
      envs.Step(batch);
      for (size_t i = 0; i < static_cast<size_t>(n); ++i) {
        if (done[i]) continue;
        returns[i] += envs.rewards()[i];
        if (envs.terminated()[i] || envs.truncated()[i]) {
          done[i] = 1;
          --remaining;
        }
      }
    }
    double sum = 0;
    for (double r : returns) sum += r;
    return sum / n;
  }

  env::VectorEnv& EvalEnvs(int j) {
    if (eval_envs_.empty()) eval_envs_.resize(tasks_.size());
    auto& slot = eval_envs_[static_cast<size_t>(j)];
    if (!slot) slot = MakeVector(tasks_[static_cast<size_t>(j)], o_.eval_episodes);
    return *slot;
  }

  std::vector<double> EvaluateTasks(bool only_training_task) {
    const auto t0 = Clock::now();
    std::vector<double> returns(tasks_.size(), std::numeric_limits<double>::quiet_NaN());
    for (int j = 0; j < static_cast<int>(tasks_.size()); ++j) {
      if (only_training_task && j != task_) continue;
      returns[static_cast<size_t>(j)] = EvaluateTask(j);
    }
    ++eval_count_;
    seconds_eval_ += Since(t0);
    return returns;
  }

  void EvaluateAll() {
    EvalRow row;
    row.iteration = global_iteration_;
    row.env_steps = total_steps_;
    row.task = task_;
    // A single-task expert only knows its own task.
    row.returns = EvaluateTasks(ste_);
    eval_rows_.push_back(std::move(row));
    WriteFileAtomic(spec_.dir + "/eval.csv", EvalCsv(eval_rows_, task_names_));
  }

  void FlushLogs() {
    WriteFileAtomic(spec_.dir + "/eval.csv", EvalCsv(eval_rows_, task_names_));
    WriteFileAtomic(spec_.dir + "/train.csv", TrainCsv(train_rows_, statistic_names_));
  }

  void WriteRunConfig() {
    Json config = {{"experiment", o_.experiment},
                   {"method", spec_.method},
                   {"seed", spec_.seed},
                   {"method_config", spec_.method_config},
                   {"steps_per_task", o_.steps_per_task},
                   {"num_workers", o_.num_workers},
                   {"eval_interval", o_.eval_interval},
                   {"eval_episodes", o_.eval_episodes},
                   {"label_dim", o_.label_dim}};
    WriteFileAtomic(spec_.dir + "/config.yaml", ToYaml(config));
  }

  void SaveCheckpoint(int next_task, const env::VectorEnv* envs) {
    const auto t0 = Clock::now();
    const bool agent_needed = agent_ && !(ste_ && envs == nullptr);
    Json eval = Json::array(), train = Json::array();
    for (const auto& r : eval_rows_) eval.push_back(ToJson(r));
    for (const auto& r : train_rows_) train.push_back(ToJson(r));
    Json state = {{"method", spec_.method},
                  {"seed", spec_.seed},
                  {"num_tasks", tasks_.size()},
                  {"next_task", next_task},
                  {"mid_task", envs != nullptr},
                  {"iteration_in_task", iteration_in_task_},
                  {"global_iteration", global_iteration_},
                  {"total_steps", total_steps_},
                  {"eval_count", eval_count_},
                  {"has_agent", agent_needed},
                  {"wall_seconds", previous_wall_ + Since(start_)},
                  {"seconds", {seconds_env_, seconds_inference_, seconds_update_, seconds_eval_}},
                  {"eval_rows", eval},
                  {"train_rows", train},
                  {"statistic_names", statistic_names_}};
    if (envs) state["train_envs"] = envs->GetState();
    checkpoint_.Save(state, [&](const std::string& staging) {
      if (agent_needed) {
        fs::create_directories(staging + "/agent");
        agent_->Save(staging + "/agent");
      }
    });
    last_checkpoint_task_ = envs != nullptr ? next_task : next_task - 1;
    last_checkpoint_iteration_ = global_iteration_;
    seconds_checkpoint_ += Since(t0);
    FlushLogs();
  }

  // The checkpoint is this run's: its method, seed and task count (a checkpoint copied or moved
  // from another run's folder is refused, naming the key).
  void CheckIdentity(const experiment::StateReader& r, const Json& state) const {
    const auto num_tasks = static_cast<int64_t>(tasks_.size());
    if (state.contains("method") && state["method"] != spec_.method) {
      r.Fail("method", "is " + state["method"].dump() + "; this run is '" + spec_.method + "'");
    }
    if (state.contains("seed") && state["seed"] != spec_.seed) {
      r.Fail("seed", "is " + state["seed"].dump() + "; this run's seed is " +
                         std::to_string(spec_.seed) + " (a checkpoint of another run)");
    }
    if (state.contains("num_tasks") && state["num_tasks"] != num_tasks) {
      r.Fail("num_tasks", "is " + state["num_tasks"].dump() + "; the experiment has " +
                              std::to_string(num_tasks) + " tasks");
    }
  }

  // Restores the run from its checkpoint (validated against this experiment); returns true if it
  // stopped mid-task.
  bool LoadCheckpoint(std::unique_ptr<env::VectorEnv>* envs) {
    const auto snapshot = checkpoint_.Load();
    if (!snapshot) return false;  // nothing saved yet: start afresh
    const Json& state = snapshot->state;
    const experiment::StateReader r(state, snapshot->dir + "/state.json");
    const auto num_tasks = static_cast<int64_t>(tasks_.size());
    CheckIdentity(r, state);
    task_ = static_cast<int>(r.Int("next_task", 0, num_tasks));
    const bool mid_task = r.Bool("mid_task");
    if (mid_task && task_ >= num_tasks) r.Fail("mid_task", "is true after the last task");
    const int64_t max_steps = o_.steps_per_task * num_tasks;
    global_iteration_ = r.Int("global_iteration", 0, max_steps);
    iteration_in_task_ = r.Int("iteration_in_task", 0, global_iteration_);
    const int64_t low = o_.steps_per_task * task_;
    const int64_t high = o_.steps_per_task * (task_ + (mid_task ? 1 : 0));
    total_steps_ = r.Int("total_steps", mid_task ? low : high, high);
    eval_count_ = r.Int("eval_count", 0, global_iteration_ + num_tasks + 1);
    previous_wall_ = r.Number("wall_seconds", 0.0, 1e12);
    const auto seconds = r.Numbers("seconds", 4);
    for (double s : seconds) {
      if (s < 0) r.Fail("seconds", "holds a negative time");
    }
    seconds_env_ = seconds[0];
    seconds_inference_ = seconds[1];
    seconds_update_ = seconds[2];
    seconds_eval_ = seconds[3];
    statistic_names_ = r.Strings("statistic_names");
    try {
      for (const auto& row : r.Array("eval_rows")) eval_rows_.push_back(EvalRowFromJson(row));
      for (const auto& row : r.Array("train_rows")) train_rows_.push_back(TrainRowFromJson(row));
    } catch (const Json::exception& e) {
      r.Fail("eval_rows/train_rows", std::string("holds a malformed row: ") + e.what());
    }
    for (const auto& row : eval_rows_) {
      if (row.returns.size() != tasks_.size() || row.iteration > global_iteration_) {
        r.Fail("eval_rows", "holds a row that does not fit this experiment");
      }
    }
    if (static_cast<int64_t>(train_rows_.size()) != global_iteration_) {
      r.Fail("train_rows", "holds " + std::to_string(train_rows_.size()) + " rows for " +
                               std::to_string(global_iteration_) + " iterations");
    }
    for (const auto& row : train_rows_) {
      if (row.values.size() != statistic_names_.size()) {
        r.Fail("train_rows", "holds a row of " + std::to_string(row.values.size()) +
                                 " statistics for the " + std::to_string(statistic_names_.size()) +
                                 " names of statistic_names");
      }
      if (row.task < 0 || row.task >= num_tasks) {
        r.Fail("train_rows", "holds a row of task " + std::to_string(row.task));
      }
    }
    if (!train_rows_.empty() && train_rows_.back().env_steps != total_steps_) {
      r.Fail("total_steps", "disagrees with the last training row");
    }
    const bool has_agent = r.Bool("has_agent");
    const bool agent_expected = ste_ ? mid_task : (task_ > 0 || mid_task);
    if (has_agent != agent_expected) {
      r.Fail("has_agent", has_agent ? "is true where no agent is kept"
                                    : "is false, but this point of the run needs the agent");
    }
    if (spec_.steps_done) spec_.steps_done->fetch_add(total_steps_);
    if (has_agent) {
      agent_ = NewAgent();
      try {
        agent_->Load(snapshot->dir + "/agent");
      } catch (const std::exception& e) {
        throw RuntimeFailure("checkpoint " + snapshot->dir +
                             "/agent cannot be loaded: " + FirstLine(e));
      }
      if (agent_->StatisticNames() != statistic_names_) {
        r.Fail("statistic_names", "do not match the method's statistics");
      }
    }
    if (mid_task) {
      *envs = MakeVector(tasks_[static_cast<size_t>(task_)], o_.num_workers);
      try {
        (*envs)->SetState(r.At("train_envs"));
      } catch (const std::exception& e) {
        r.Fail("train_envs", "cannot be restored: " + FirstLine(e));
      }
    }
    last_checkpoint_task_ = mid_task ? task_ : task_ - 1;
    last_checkpoint_iteration_ = global_iteration_;
    return mid_task;
  }

  CurriculumSummary Summary(const std::vector<double>& final_eval) const {
    CurriculumSummary s;
    s.run.experiment = o_.experiment;
    s.run.method = spec_.method;
    s.run.seed = spec_.seed;
    s.run.wall_seconds = previous_wall_ + Since(start_);
    s.run.env_steps = total_steps_;
    const auto& type = MethodRegistry::Global().Get(spec_.method, "method");
    s.run.single_task_expert = type.single_task_expert;
    s.run.reports_forward_transfer = type.reports_forward_transfer;
    s.run.timing.seconds_env = seconds_env_;
    s.run.timing.seconds_inference = seconds_inference_;
    s.run.timing.seconds_update = seconds_update_;
    s.run.timing.seconds_evaluation = seconds_eval_;
    s.run.timing.seconds_task_end = seconds_task_end_;
    s.run.timing.seconds_checkpoint = seconds_checkpoint_;
    s.run.timing.env_steps_per_second =
        s.run.wall_seconds > 0 ? total_steps_ / s.run.wall_seconds : 0.0;
    for (const auto& row : eval_rows_) {
      for (double v : row.returns) {
        if (!std::isnan(v)) s.total_eval += v;
      }
    }
    for (double v : final_eval) s.final_eval.push_back(OptionalValue(v));
    s.task_names = task_names_;
    return s;
  }

  Json Finish() {
    // Evaluation after the last task: every task under the final parameters. A single-task expert
    // has one agent per task; its final figures are its last evaluations.
    std::vector<double> final_eval;
    if (ste_) {
      final_eval.assign(tasks_.size(), std::numeric_limits<double>::quiet_NaN());
      for (const auto& row : eval_rows_) {
        final_eval[static_cast<size_t>(row.task)] = row.returns[static_cast<size_t>(row.task)];
      }
    } else {
      final_eval = EvaluateTasks(false);
    }
    if (agent_) {
      const Json analysis = agent_->Analysis();
      if (!analysis.empty()) WriteFileAtomic(spec_.dir + "/analysis.json", analysis.dump(1));
    }
    FlushLogs();
    const CurriculumSummary summary = Summary(final_eval);
    summary.Write(spec_.dir + "/summary.json");
    return summary.ToJson();
  }

  RunOutcome EvaluateOnly() {
    const auto snapshot = checkpoint_.Load();
    if (!snapshot) {
      throw UsageError("--eval-only: no checkpoint in " + spec_.dir + "; train the run first");
    }
    const experiment::StateReader r(snapshot->state, snapshot->dir + "/state.json");
    const auto num_tasks = static_cast<int64_t>(tasks_.size());
    CheckIdentity(r, snapshot->state);
    if (!r.Bool("has_agent")) {
      throw UsageError("--eval-only: the checkpoint in " + snapshot->dir +
                       " holds no trained agent" +
                       (ste_ ? " (a single-task expert keeps none after its last task)" : ""));
    }
    task_ = static_cast<int>(r.Int("next_task", 0, num_tasks)) - 1;
    // The final evaluation of an uninterrupted run used this evaluation count's seeds.
    eval_count_ = r.Int("eval_count", 0, std::numeric_limits<int32_t>::max());
    agent_ = NewAgent();
    try {
      agent_->Load(snapshot->dir + "/agent");
    } catch (const std::exception& e) {
      throw RuntimeFailure("checkpoint " + snapshot->dir +
                           "/agent cannot be loaded: " + FirstLine(e));
    }
    start_ = Clock::now();
    const auto returns = EvaluateTasks(false);
    Json out = {{"method", spec_.method},
                {"seed", spec_.seed},
                {"task_names", task_names_},
                {"checkpoint",
                 {{"next_task", task_ + 1},
                  {"mid_task", r.Bool("mid_task")},
                  {"global_iteration", r.At("global_iteration")}}}};
    Json values = Json::array();
    for (double v : returns) values.push_back(std::isnan(v) ? Json(nullptr) : Json(v));
    out["eval"] = values;
    WriteFileAtomic(spec_.dir + "/eval_only.json", out.dump(2) + "\n");
    RunOutcome outcome;
    outcome.status = RunStatus::kCompleted;
    outcome.summary = out;
    return outcome;
  }

  const RunSpec& spec_;
  const CurriculumOptions& o_;
  const std::vector<TaskSpec>& tasks_;
  const bool ste_;
  experiment::RunCheckpoint checkpoint_;
  std::vector<std::string> task_names_;
  AgentContext context_;
  std::unique_ptr<Agent> agent_;
  std::vector<std::unique_ptr<env::VectorEnv>> eval_envs_;
  std::vector<EvalRow> eval_rows_;
  std::vector<TrainRow> train_rows_;
  std::vector<std::string> statistic_names_;
  int task_ = 0;
  int64_t iteration_in_task_ = 0;
  int64_t global_iteration_ = 0;
  int64_t total_steps_ = 0;
  int64_t eval_count_ = 0;
  int last_checkpoint_task_ = -1;
  int64_t last_checkpoint_iteration_ = -1;
  Clock::time_point start_ = Clock::now();
  double previous_wall_ = 0;
  double seconds_env_ = 0, seconds_inference_ = 0, seconds_update_ = 0, seconds_eval_ = 0;
  double seconds_task_end_ = 0, seconds_checkpoint_ = 0;  // this process only (not checkpointed)
};

}  // namespace

bool IsSingleTaskExpert(const std::string& method) {
  const auto& registry = MethodRegistry::Global();
  return registry.Contains(method) && registry.Get(method, "method").single_task_expert;
}

RunOutcome ExecuteRun(const RunSpec& spec) {
  CurriculumRun run(spec);
  return run.Execute();
}

}  // namespace neuromod::lifelong
