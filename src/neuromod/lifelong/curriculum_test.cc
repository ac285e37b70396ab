// The curriculum protocol with a scripted, torch-free agent: evaluation schedule and CSV layout,
// single-task-expert layout, forward transfer by hand, checkpoint/resume equals uninterrupted.
#include "neuromod/lifelong/curriculum.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "neuromod/core/config_io.h"
#include "neuromod/core/files.h"
#include "neuromod/core/rng.h"
#include "neuromod/lifelong/agent.h"
#include "neuromod/lifelong/curriculum_run.h"
#include "neuromod/lifelong/forward_transfer.h"

namespace neuromod::lifelong {
namespace {
namespace curriculum_test {
namespace fs = std::filesystem;

// Knows the CT-graph's optimal actions for a task once it has trained on it for at least two
// iterations; otherwise acts 0. Trains by stepping random actions from its own RNG, which it
// checkpoints, so resumed runs can be compared with uninterrupted ones.
class ScriptedAgent : public Agent {
 public:
  explicit ScriptedAgent(const AgentContext& c)
      : rng_(c.seed), num_tasks_(c.num_tasks), context_(c) {
    learned_.assign(static_cast<size_t>(c.num_tasks), 0);
  }
  void BeginTask(const TaskId& task) override { training_ = task; }
  IterationStats TrainIteration(env::VectorEnv& envs) override {
    IterationStats s;
    std::vector<int64_t> actions(static_cast<size_t>(envs.num_envs()));
    for (int t = 0; t < 8; ++t) {
      for (auto& a : actions) a = static_cast<int64_t>(rng_.Below(3));
      envs.Step(actions);
      for (int i = 0; i < envs.num_envs(); ++i) {
        if (envs.terminated()[i]) s.episode_returns.push_back(envs.episode_returns()[i]);
      }
      s.env_steps += envs.num_envs();
    }
    s.values = {rng_.Uniform()};
    learned_[static_cast<size_t>(training_.index)] += 1;
    return s;
  }
  void EndTask() override {}
  void SelectTask(const TaskId& task) override { selected_ = task; }
  std::vector<std::string> StatisticNames() const override { return {"policy_loss"}; }
  const env::Space& observation_space() const override { return context_.observation_space; }
  const env::Space& action_space() const override { return context_.action_space; }
  void Act(std::span<const std::byte>, int batch, env::ActMode, env::ActionBatch out) override {
    std::span<int64_t> actions = out.discrete;
    // Optimal for goal `label` of a depth-3 CT-graph: 0, 0, b1, 0, b2, 0, b3, 0, 0, ...
    for (int i = 0; i < batch; ++i) {
      const int t = step_[static_cast<size_t>(i)]++;
      int64_t a = 0;
      if (learned_[static_cast<size_t>(selected_.index)] >= 2 && t >= 2 && t % 2 == 0 && t <= 6) {
        const int k = (t - 2) / 2;
        a = 1 + ((selected_.label >> (2 - k)) & 1);
      }
      actions[static_cast<size_t>(i)] = a;
    }
  }
  std::vector<float> ActionProbabilities(std::span<const std::byte>) override { return {1, 0, 0}; }
  void Save(const std::string& dir) const override {
    Json j = {{"learned", learned_}, {"training", training_.index}, {"label", training_.label}};
    WriteFileAtomic(dir + "/scripted.json", j.dump());
    WriteFileAtomic(dir + "/rng.bin",
                    std::string(reinterpret_cast<const char*>(&rng_), sizeof rng_));
  }
  void Load(const std::string& dir) override {
    const Json j = Json::parse(ReadFile(dir + "/scripted.json"));
    learned_ = j["learned"].get<std::vector<int>>();
    training_ = {j["training"].get<int>(), j["label"].get<int>()};
    const std::string bytes = ReadFile(dir + "/rng.bin");
    std::memcpy(&rng_, bytes.data(), sizeof rng_);
  }
  // Episode step counters per evaluation copy; reset whenever a task is selected.
  void ResetSteps(int n) { step_.assign(static_cast<size_t>(n), 0); }

 private:
  Rng rng_;
  int num_tasks_;
  AgentContext context_;
  std::vector<int> learned_;
  TaskId training_, selected_;
  std::vector<int> step_ = std::vector<int>(64, 0);
};

// Step counters must restart per evaluation: wrap SelectTask.
class ScriptedAgentWithReset : public ScriptedAgent {
 public:
  using ScriptedAgent::ScriptedAgent;
  void SelectTask(const TaskId& task) override {
    ScriptedAgent::SelectTask(task);
    ResetSteps(64);
  }
};

NEUROMOD_REGISTER_METHOD((MethodType{
    "test-scripted", "scripted agent for protocol tests", [] { return Json::object(); },
    [](const Json&, const AgentContext& c) -> std::unique_ptr<Agent> {
      return std::make_unique<ScriptedAgentWithReset>(c);
    }}));
NEUROMOD_REGISTER_METHOD((MethodType{
    "test-scripted-ste", "single-task expert (protocol test stand-in)",
    [] { return Json::object(); },
    [](const Json&, const AgentContext& c) -> std::unique_ptr<Agent> {
      return std::make_unique<ScriptedAgentWithReset>(c);
    },
    /*single_task_expert=*/true}));

Json TinyCurriculum() {
  Json c = ParseYaml(R"(
experiment: tiny
kind: curriculum
methods: [test-scripted]
label_dim: 8
steps_per_task: 128
num_workers: 4
eval_interval: 1
eval_episodes: 2
checkpoint_interval: 3
tasks:
  - {name: a, env: ctgraph, set: {goal: 1}, label: 1}
  - {name: b, env: ctgraph, set: {goal: 6}, label: 6}
)");
  return c;
}

struct Fixture {
  CurriculumOptions options;
  std::vector<TaskSpec> tasks;
  Fixture() {
    options = CurriculumSchema().Parse(TinyCurriculum());
    tasks = ParseTasks(options.tasks, std::string(NEUROMOD_SOURCE_DIR) + "/configs", 8);
  }
  RunSpec Spec(const std::string& method, const std::string& dir) {
    RunSpec s;
    s.options = &options;
    s.tasks = &tasks;
    s.method = method;
    s.seed = 3;
    s.dir = dir;
    return s;
  }
};

fs::path Temp(const std::string& name) {
  auto p = fs::temp_directory_path() / ("neuromod_curriculum_" + name + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

TEST(Curriculum, EvaluatesEveryTaskOnScheduleAndLearnsWhatTheAgentKnows) {
  Fixture f;
  const auto dir = Temp("schedule");
  const RunOutcome out = ExecuteRun(f.Spec("test-scripted", dir.string()));
  ASSERT_TRUE(out.completed()) << out.error;
  // 128 steps per task / 32 steps per iteration = 4 iterations per task, eval after each.
  ASSERT_EQ(out.eval_rows.size(), 8u);
  for (size_t r = 0; r < 8; ++r) {
    EXPECT_EQ(out.eval_rows[r].iteration, static_cast<int64_t>(r + 1));
    EXPECT_EQ(out.eval_rows[r].task, r < 4 ? 0 : 1);
    ASSERT_EQ(out.eval_rows[r].returns.size(), 2u);
  }
  // Task a is solved from its 2nd iteration on and stays solved; task b from its 2nd.
  EXPECT_EQ(out.eval_rows[0].returns[0], 0.0);
  EXPECT_EQ(out.eval_rows[1].returns[0], 1.0);
  EXPECT_EQ(out.eval_rows[7].returns[0], 1.0);
  EXPECT_EQ(out.eval_rows[4].returns[1], 0.0);
  EXPECT_EQ(out.eval_rows[5].returns[1], 1.0);
  const Json summary = Json::parse(ReadFile((dir / "summary.json").string()));
  // total_eval: rows 1..7 of task a (7) + rows 5..7 of task b (3).
  EXPECT_DOUBLE_EQ(summary["total_eval"].get<double>(), 10.0);
  EXPECT_EQ(summary["final_eval"], Json::array({1.0, 1.0}));
  EXPECT_EQ(summary["env_steps"], 256);
  std::vector<std::string> names;
  const auto rows = ReadEvalCsv((dir / "eval.csv").string(), &names);
  EXPECT_EQ(names, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(rows.size(), 8u);
  fs::remove_all(dir);
}

TEST(Curriculum, ResumeAfterAKillEqualsAnUninterruptedRun) {
  Fixture f;
  const auto straight = Temp("straight");
  const auto resumed = Temp("resumed");
  ASSERT_TRUE(ExecuteRun(f.Spec("test-scripted", straight.string())).completed());
  // Checkpoints fall at iterations 3 (mid task a), 4 (task boundary) and 6 (mid task b): stop
  // before any checkpoint, after the boundary one, and after a mid-task one.
  for (int64_t stop : {2, 5, 7}) {
    fs::remove_all(resumed);
    RunSpec first = f.Spec("test-scripted", resumed.string());
    first.stop_after_iterations = stop;
    EXPECT_FALSE(ExecuteRun(first).completed());
    RunSpec second = f.Spec("test-scripted", resumed.string());
    second.resume = true;
    ASSERT_TRUE(ExecuteRun(second).completed());
    EXPECT_EQ(ReadFile((straight / "eval.csv").string()), ReadFile((resumed / "eval.csv").string()))
        << "stop " << stop;
    EXPECT_EQ(ReadFile((straight / "train.csv").string()),
              ReadFile((resumed / "train.csv").string()))
        << "stop " << stop;
  }
  fs::remove_all(straight);
  fs::remove_all(resumed);
}

TEST(Curriculum, SingleTaskExpertEvaluatesOnlyItsTaskInItsWindow) {
  Fixture f;
  const auto dir = Temp("ste");
  const RunOutcome out = ExecuteRun(f.Spec("test-scripted-ste", dir.string()));
  ASSERT_TRUE(out.completed()) << out.error;
  ASSERT_EQ(out.eval_rows.size(), 8u);
  EXPECT_FALSE(std::isnan(out.eval_rows[0].returns[0]));
  EXPECT_TRUE(std::isnan(out.eval_rows[0].returns[1]));
  EXPECT_TRUE(std::isnan(out.eval_rows[5].returns[0]));
  EXPECT_EQ(out.eval_rows[5].returns[1], 1.0);
  fs::remove_all(dir);
}

TEST(ForwardTransfer, ContinualWorldFormulaByHand) {
  // Task 0 window: rows with task 0; the method averages 0.5, the expert 0.25:
  // FT_0 = (0.5 - 0.25) / (1 - 0.25) = 1/3. Task 1: method 1.0, expert 1.0 -> the raw
  // difference 0 (metrics' convention for a perfect expert).
  const double nan = std::nan("");
  std::vector<EvalRow> method = {{1, 10, 0, {0.0, 0.0}},
                                 {2, 20, 0, {1.0, 0.0}},
                                 {3, 30, 1, {1.0, 1.0}},
                                 {4, 40, 1, {1.0, 1.0}}};
  std::vector<EvalRow> expert = {{1, 10, 0, {0.0, nan}},
                                 {2, 20, 0, {0.5, nan}},
                                 {3, 30, 1, {nan, 1.0}},
                                 {4, 40, 1, {nan, 1.0}}};
  const ForwardTransfer ft = ComputeForwardTransfer(method, expert, 2);
  ASSERT_EQ(ft.per_task.size(), 2u);
  EXPECT_NEAR(ft.per_task[0], 1.0 / 3.0, 1e-12);
  EXPECT_EQ(ft.per_task[1], 0.0);
  EXPECT_NEAR(ft.mean, 1.0 / 6.0, 1e-12);
}

TEST(Curriculum, BadTaskEntriesAreConfigErrors) {
  Json c = TinyCurriculum();
  c["tasks"][0]["label"] = 9;  // label_dim is 8
  const auto o = CurriculumSchema().Parse(c);
  EXPECT_THROW(ParseTasks(o.tasks, ".", 8), ConfigError);
  Json d = TinyCurriculum();
  d["tasks"][1]["colour"] = "red";
  EXPECT_THROW(ParseTasks(CurriculumSchema().Parse(d).tasks, ".", 8), ConfigError);
  Json e = TinyCurriculum();
  e["tasks"][0]["set"] = Json{{"goal", 99}};
  EXPECT_THROW(ParseTasks(CurriculumSchema().Parse(e).tasks, ".", 8), ConfigError);
}

}  // namespace curriculum_test
}  // namespace
}  // namespace neuromod::lifelong
