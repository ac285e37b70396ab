#include "neuromod/lifelong/curriculum_run.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include "neuromod/core/config_io.h"
#include "neuromod/core/files.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/registry.h"
#include "neuromod/lifelong/agent.h"

namespace neuromod::lifelong {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::unique_ptr<env::VectorEnv> MakeVector(const TaskSpec& task, int copies) {
  std::vector<std::unique_ptr<env::Environment>> envs;
  for (int i = 0; i < copies; ++i) envs.push_back(env::MakeEnvironment(task.env, task.env_config));
  return std::make_unique<env::VectorEnv>(std::move(envs));
}

class CurriculumRun {
 public:
  explicit CurriculumRun(const RunSpec& spec)
      : spec_(spec), o_(*spec.options), tasks_(*spec.tasks), ste_(IsSingleTaskExpert(spec.method)) {
    for (const auto& t : tasks_) task_names_.push_back(t.name);
    auto probe = env::MakeEnvironment(tasks_[0].env, tasks_[0].env_config);
    context_.observation_space = probe->observation_space();
    context_.action_space = probe->action_space();
    context_.num_tasks = static_cast<int>(tasks_.size());
    context_.label_dim = o_.label_dim;
    context_.threads = 1;
    for (const auto& t : tasks_) {
      auto e = env::MakeEnvironment(t.env, t.env_config);
      if (e->observation_space().bytes() != context_.observation_space.bytes() ||
          !(e->action_space() == context_.action_space)) {
        throw ConfigError("config key 'tasks': task '" + t.name +
                          "' has a different observation or action space from task '" +
                          tasks_[0].name + "'; a curriculum's tasks must share them");
      }
    }
  }

  RunOutcome Execute() {
    RunOutcome outcome;
    fs::create_directories(spec_.dir);
    const std::string summary_path = spec_.dir + "/summary.json";
    if (spec_.eval_only) return EvaluateOnly();
    if (spec_.resume && FileExists(summary_path)) {
      outcome.completed = true;
      outcome.summary = Json::parse(ReadFile(summary_path));
      outcome.eval_rows = ReadEvalCsv(spec_.dir + "/eval.csv", nullptr);
      return outcome;
    }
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
          outcome.error = std::string(e.what()) + " (task " + std::to_string(task_) +
                          ", iteration " + std::to_string(global_iteration_ + 1) +
                          "); the last good checkpoint is kept in " + spec_.dir + "/checkpoint";
          FlushLogs();
          return outcome;
        }
        Record(stats);
        if (spec_.steps_done) spec_.steps_done->fetch_add(stats.env_steps);
        if (global_iteration_ % o_.eval_interval == 0) EvaluateAll();
        if (o_.checkpoint_interval > 0 && global_iteration_ % o_.checkpoint_interval == 0 &&
            total_steps_ < task_end) {
          SaveCheckpoint(task_, envs.get());
        }
        if (spec_.stop_after_iterations > 0 && global_iteration_ >= spec_.stop_after_iterations) {
          outcome.error = "stopped after " + std::to_string(global_iteration_) + " iterations";
          return outcome;
        }
      }
      agent_->EndTask();
      SaveCheckpoint(task_ + 1, nullptr);
    }
    outcome.summary = Finish();
    outcome.eval_rows = eval_rows_;
    outcome.completed = true;
    return outcome;
  }

 private:
  TaskId TrainingTaskId() const { return TaskIdFor(task_); }
  TaskId TaskIdFor(int j) const {
    return TaskId{ste_ ? 0 : j, tasks_[static_cast<size_t>(j)].label};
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
    train_rows_.push_back(row);
  }

  // Mean greedy return of `episodes` episodes of task j under the agent's current parameters.
  double EvaluateTask(int j) {
    auto& envs = EvalEnvs(j);
    agent_->SelectTask(TaskIdFor(j));
    envs.Reset(DeriveSeed(DeriveSeed(spec_.seed, 0xE7A1),
                          static_cast<uint64_t>(eval_count_) * 4096 + static_cast<uint64_t>(j)));
    const int n = envs.num_envs();
    std::vector<double> returns(static_cast<size_t>(n), 0.0);
    std::vector<uint8_t> done(static_cast<size_t>(n), 0);
    std::vector<int64_t> actions(static_cast<size_t>(n), 0);
    int remaining = n;
    for (int t = 0; t < o_.eval_max_episode_steps && remaining > 0; ++t) {
      agent_->ActGreedy(envs.observations(), n, actions);
      envs.Step(actions);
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
    const std::string dir = spec_.dir + "/checkpoint";
    const std::string fresh = dir + ".new";
    const std::string old = dir + ".old";
    fs::remove_all(fresh);
    fs::create_directories(fresh + "/agent");
    const bool agent_needed = agent_ && !(ste_ && envs == nullptr);
    if (agent_needed) agent_->Save(fresh + "/agent");
    Json eval = Json::array(), train = Json::array();
    for (const auto& r : eval_rows_) eval.push_back(ToJson(r));
    for (const auto& r : train_rows_) train.push_back(ToJson(r));
    Json state = {{"next_task", next_task},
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
    WriteFileAtomic(fresh + "/state.json", state.dump());
    // Swap in the new checkpoint; a crash at any point leaves a complete one on disk.
    if (fs::exists(dir)) fs::rename(dir, old);
    fs::rename(fresh, dir);
    fs::remove_all(old);
    FlushLogs();
  }

  // The complete checkpoint on disk: `checkpoint`, or `checkpoint.old` if a crash interrupted
  // SaveCheckpoint between its two renames; empty if there is none.
  std::string CheckpointDir() const {
    for (const char* name : {"/checkpoint", "/checkpoint.old"}) {
      if (fs::exists(spec_.dir + name + "/state.json")) return spec_.dir + name;
    }
    return "";
  }

  // Restores the run from its checkpoint; returns true if it stopped mid-task.
  bool LoadCheckpoint(std::unique_ptr<env::VectorEnv>* envs) {
    const std::string dir = CheckpointDir();
    if (dir.empty()) return false;  // nothing saved yet: start afresh
    const Json state = Json::parse(ReadFile(dir + "/state.json"));
    task_ = state.at("next_task").get<int>();
    iteration_in_task_ = state.at("iteration_in_task").get<int64_t>();
    global_iteration_ = state.at("global_iteration").get<int64_t>();
    total_steps_ = state.at("total_steps").get<int64_t>();
    eval_count_ = state.at("eval_count").get<int64_t>();
    previous_wall_ = state.at("wall_seconds").get<double>();
    const auto seconds = state.at("seconds").get<std::vector<double>>();
    seconds_env_ = seconds[0];
    seconds_inference_ = seconds[1];
    seconds_update_ = seconds[2];
    seconds_eval_ = seconds[3];
    for (const auto& r : state.at("eval_rows")) eval_rows_.push_back(EvalRowFromJson(r));
    for (const auto& r : state.at("train_rows")) train_rows_.push_back(TrainRowFromJson(r));
    statistic_names_ = state.at("statistic_names").get<std::vector<std::string>>();
    if (spec_.steps_done) spec_.steps_done->fetch_add(total_steps_);
    if (state.at("has_agent").get<bool>()) {
      agent_ = NewAgent();
      agent_->Load(dir + "/agent");
    }
    const bool mid_task = state.at("mid_task").get<bool>();
    if (mid_task) {
      *envs = MakeVector(tasks_[static_cast<size_t>(task_)], o_.num_workers);
      (*envs)->SetState(state.at("train_envs"));
    }
    return mid_task;
  }

  Json Summary(const std::vector<double>& final_eval) const {
    double total = 0;
    for (const auto& row : eval_rows_) {
      for (double v : row.returns) {
        if (!std::isnan(v)) total += v;
      }
    }
    Json final_json = Json::array();
    for (double v : final_eval) final_json.push_back(std::isnan(v) ? Json(nullptr) : Json(v));
    const double wall = previous_wall_ + Since(start_);
    return {{"experiment", o_.experiment},
            {"method", spec_.method},
            {"seed", spec_.seed},
            {"wall_seconds", wall},
            {"env_steps", total_steps_},
            {"total_eval", total},
            {"forward_transfer", {{"mean", nullptr}, {"per_task", Json::array()}}},
            {"final_eval", final_json},
            {"task_names", task_names_},
            {"timing",
             {{"seconds_env", seconds_env_},
              {"seconds_inference", seconds_inference_},
              {"seconds_update", seconds_update_},
              {"seconds_evaluation", seconds_eval_},
              {"env_steps_per_second", wall > 0 ? total_steps_ / wall : 0.0}}}};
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
    Json summary = Summary(final_eval);
    WriteFileAtomic(spec_.dir + "/summary.json", summary.dump(2) + "\n");
    return summary;
  }

  RunOutcome EvaluateOnly() {
    RunOutcome outcome;
    const std::string dir = CheckpointDir();
    if (dir.empty()) {
      throw UsageError("eval_only: no checkpoint in " + spec_.dir + "; train the run first");
    }
    const Json state = Json::parse(ReadFile(dir + "/state.json"));
    if (!state.at("has_agent").get<bool>()) {
      throw UsageError("eval_only: the checkpoint in " + dir + " holds no trained agent");
    }
    task_ = state.at("next_task").get<int>() - 1;
    agent_ = NewAgent();
    agent_->Load(dir + "/agent");
    start_ = Clock::now();
    const auto returns = EvaluateTasks(false);
    Json out = {{"method", spec_.method}, {"seed", spec_.seed}, {"task_names", task_names_}};
    Json values = Json::array();
    for (double v : returns) values.push_back(v);
    out["eval"] = values;
    WriteFileAtomic(spec_.dir + "/eval_only.json", out.dump(2) + "\n");
    outcome.completed = true;
    outcome.summary = out;
    return outcome;
  }

  const RunSpec& spec_;
  const CurriculumOptions& o_;
  const std::vector<TaskSpec>& tasks_;
  const bool ste_;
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
  Clock::time_point start_ = Clock::now();
  double previous_wall_ = 0;
  double seconds_env_ = 0, seconds_inference_ = 0, seconds_update_ = 0, seconds_eval_ = 0;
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
