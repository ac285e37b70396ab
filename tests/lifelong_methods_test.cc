// The real Chapter 5 methods through the curriculum protocol on a short CT8: determinism,
// checkpoint/resume equals an uninterrupted run, and every method completes with sane outputs.
#include <gtest/gtest.h>

#include <filesystem>

#include "neuromod/core/config_io.h"
#include "neuromod/core/files.h"
#include "neuromod/experiment/run_checkpoint.h"
#include "neuromod/lifelong/curriculum.h"
#include "neuromod/lifelong/curriculum_run.h"
#include "neuromod/nn/runtime.h"

namespace neuromod::lifelong {
namespace {
namespace lifelong_methods_test {
namespace fs = std::filesystem;

struct ShortCt8 {
  CurriculumOptions options;
  std::vector<TaskSpec> tasks;
  ShortCt8() {
    nn::SetTorchThreads(1);
    Json c = LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/experiments/ct8.yaml");
    c["steps_per_task"] = 2048;  // 4 iterations of 4 workers x 128 steps
    c["eval_interval"] = 2;
    c["checkpoint_interval"] = 3;
    c["tasks"] = Json(std::vector<Json>(c["tasks"].begin(), c["tasks"].begin() + 3));
    options = CurriculumSchema().Parse(c);
    tasks = ParseTasks(options.tasks, std::string(NEUROMOD_SOURCE_DIR) + "/configs", 8);
  }
  RunSpec Spec(const std::string& method, const fs::path& dir) const {
    RunSpec s;
    s.options = &options;
    s.tasks = &tasks;
    s.method = method;
    s.method_config = MethodConfig(options, method);
    s.seed = 1;
    s.dir = dir.string();
    return s;
  }
};

fs::path Temp(const std::string& name) {
  auto p = fs::temp_directory_path() / ("neuromod_methods_" + name + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

class MethodsTest : public ::testing::TestWithParam<std::string> {};

TEST_P(MethodsTest, ResumeAfterAKillEqualsAnUninterruptedRun) {
  const ShortCt8 ct8;
  const auto straight = Temp("straight" + GetParam());
  const auto resumed = Temp("resumed" + GetParam());
  const RunOutcome full = ExecuteRun(ct8.Spec(GetParam(), straight));
  ASSERT_TRUE(full.completed()) << full.error;
  // 12 iterations in all; checkpoints at 3 (mid task 0), 4 (boundary), 6, 8, 9 (mid task 2).
  RunSpec first = ct8.Spec(GetParam(), resumed);
  first.stop_after_iterations = 10;
  EXPECT_FALSE(ExecuteRun(first).completed());
  RunSpec second = ct8.Spec(GetParam(), resumed);
  second.resume = true;
  const RunOutcome rest = ExecuteRun(second);
  ASSERT_TRUE(rest.completed()) << rest.error;
  EXPECT_EQ(ReadFile((straight / "eval.csv").string()), ReadFile((resumed / "eval.csv").string()));
  EXPECT_EQ(ReadFile((straight / "train.csv").string()),
            ReadFile((resumed / "train.csv").string()));
  const Json a = Json::parse(ReadFile((straight / "summary.json").string()));
  const Json b = Json::parse(ReadFile((resumed / "summary.json").string()));
  EXPECT_EQ(a["total_eval"], b["total_eval"]);
  EXPECT_EQ(a["final_eval"], b["final_eval"]);
  EXPECT_EQ(a["env_steps"], 3 * 2048);
  EXPECT_EQ(full.eval_rows.size(), 6u);
  fs::remove_all(straight);
  fs::remove_all(resumed);
}

// A checkpoint taken after a task boundary (iteration 4 ends task 0; the run is killed in
// iteration 5) resumes to the same files, analysis (the masks' learned-task counts) included.
TEST_P(MethodsTest, ResumeFromATaskBoundaryAndEvalOnlyReproduceTheRun) {
  const ShortCt8 ct8;
  const auto straight = Temp("bstraight" + GetParam());
  const auto resumed = Temp("bresumed" + GetParam());
  ASSERT_TRUE(ExecuteRun(ct8.Spec(GetParam(), straight)).completed());
  RunSpec first = ct8.Spec(GetParam(), resumed);
  first.stop_after_iterations = 5;
  EXPECT_FALSE(ExecuteRun(first).completed());
  RunSpec second = ct8.Spec(GetParam(), resumed);
  second.resume = true;
  ASSERT_TRUE(ExecuteRun(second).completed());
  for (const char* file : {"eval.csv", "train.csv"}) {
    EXPECT_EQ(ReadFile((straight / file).string()), ReadFile((resumed / file).string())) << file;
  }
  if (fs::exists(straight / "analysis.json")) {
    EXPECT_EQ(ReadFile((straight / "analysis.json").string()),
              ReadFile((resumed / "analysis.json").string()));
  }
  const Json a = Json::parse(ReadFile((straight / "summary.json").string()));
  // The finished run's summary deleted: the resume re-runs the final evaluation from the final
  // checkpoint (after the last boundary) and must find the same figures.
  fs::remove(resumed / "summary.json");
  ASSERT_TRUE(ExecuteRun(second).completed());
  const Json b = Json::parse(ReadFile((resumed / "summary.json").string()));
  EXPECT_EQ(a["total_eval"], b["total_eval"]);
  EXPECT_EQ(a["final_eval"], b["final_eval"]);
  if (GetParam() != "ste") {  // an expert keeps no agent after its last task
    RunSpec eval = ct8.Spec(GetParam(), resumed);
    eval.eval_only = true;
    const RunOutcome e = ExecuteRun(eval);
    ASSERT_TRUE(e.completed()) << e.error;
    EXPECT_EQ(e.summary["eval"], a["final_eval"]);
  }
  fs::remove_all(straight);
  fs::remove_all(resumed);
}

TEST_P(MethodsTest, SameSeedSameNumbers) {
  const ShortCt8 ct8;
  const auto a = Temp("a" + GetParam());
  const auto b = Temp("b" + GetParam());
  ASSERT_TRUE(ExecuteRun(ct8.Spec(GetParam(), a)).completed());
  ASSERT_TRUE(ExecuteRun(ct8.Spec(GetParam(), b)).completed());
  EXPECT_EQ(ReadFile((a / "train.csv").string()), ReadFile((b / "train.csv").string()));
  fs::remove_all(a);
  fs::remove_all(b);
}

// A checkpoint whose files are intact (consistent checksums) but whose state does not fit the
// experiment is refused with the file and the key named — never a crash or a silent misread.
TEST(CheckpointValidation, InconsistentStatesAreNamed) {
  const ShortCt8 ct8;
  const auto dir = Temp("validate");
  RunSpec spec = ct8.Spec("ppo", dir);
  spec.stop_after_iterations = 5;  // last checkpoint: the boundary after task 0
  ExecuteRun(spec);
  experiment::RunCheckpoint checkpoint(dir.string());
  const auto snapshot = checkpoint.Load();
  ASSERT_TRUE(snapshot.has_value());
  const Json good = snapshot->state;
  const std::string agent_dir = (fs::temp_directory_path() / "neuromod_validate_agent").string();
  fs::remove_all(agent_dir);
  fs::copy(snapshot->dir + "/agent", agent_dir, fs::copy_options::recursive);
  struct Case {
    const char* key;
    Json value;
  };
  const std::vector<Case> cases = {{"next_task", 99},
                                   {"seconds", Json::array()},
                                   {"has_agent", false},
                                   {"global_iteration", -1000},
                                   {"total_steps", 12345},
                                   {"train_rows", Json::array()},
                                   {"statistic_names", Json::array({"x"})},
                                   {"mid_task", "yes"}};
  for (const auto& c : cases) {
    Json bad = good;
    bad[c.key] = c.value;
    checkpoint.Save(bad, [&](const std::string& staging) {
      fs::copy(agent_dir, staging + "/agent", fs::copy_options::recursive);
    });
    RunSpec resume = ct8.Spec("ppo", dir);
    resume.resume = true;
    try {
      ExecuteRun(resume);
      ADD_FAILURE() << c.key << " = " << c.value.dump() << " was accepted";
    } catch (const RuntimeFailure& e) {
      EXPECT_NE(std::string(e.what()).find("state.json"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.key), std::string::npos) << e.what();
    }
  }
  fs::remove_all(agent_dir);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Chapter5, MethodsTest,
                         ::testing::Values("mask-blc", "mask-lc", "mask-ri", "ewc-mh", "ewc-sh",
                                           "ppo", "ste"),
                         [](const auto& info) {
                           std::string s = info.param;
                           for (auto& c : s) {
                             if (c == '-') c = '_';
                           }
                           return s;
                         });

}  // namespace lifelong_methods_test
}  // namespace
}  // namespace neuromod::lifelong
