// The Fig. 3.4/3.5 baselines on PENN-A's trials: RL²'s inputs and trial bookkeeping, its
// determinism, and the within-trial adaptation of MAML/CAVIA.
#include "neuromod/systems/penna/penna_compare.h"

#include <gtest/gtest.h>

#include "neuromod/core/config_io.h"
#include "neuromod/env/registry.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/systems/metarl/metarl_config.h"
#include "neuromod/systems/metarl/metarl_run.h"
#include "neuromod/systems/penna/meta_trial_baseline.h"
#include "neuromod/systems/penna/rl2_baseline.h"

namespace neuromod::systems::penna {
namespace {
namespace penna_compare_test {

Json PennaD2() {
  return env::EnvironmentRegistry::Global()
      .Get("ctgraph", "environment")
      .resolve(
          LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/ctgraph/penna_d2.yaml"));
}

Rl2Options SmallRl2(bool extra) {
  Rl2Options o;
  o.extra_input = extra;
  o.streams = 3;
  o.rollout_steps = 200;
  o.hidden_size = 8;
  o.schedule.episodes = 10;  // switch in 3..7 (m = 2 below 20 episodes)
  o.schedule.tasks = 2;
  return o;
}

TEST(Rl2Baseline, ExtraInputIsThePreviousRewardDoneAndActionAndZeroAtATrialStart) {
  Rl2Trainer trainer("ctgraph", PennaD2(), SmallRl2(true), 5);
  ASSERT_EQ(trainer.input_size(), 144 + 2 + 3);
  const Rl2Iteration it = trainer.Iterate();
  const rl::RecurrentRollout& r = trainer.rollout();
  const auto in = r.inputs.accessor<float, 3>();
  const auto starts = r.starts.accessor<float, 2>();
  const auto rewards = r.rewards.accessor<float, 2>();
  const auto actions = r.actions.accessor<int64_t, 2>();
  const auto continues = r.continues.accessor<float, 2>();
  int trial_ends = 0;
  for (int64_t i = 0; i < 3; ++i) {
    double trial_sum = 0.0;
    bool whole_trial = false;  // the trial began inside this rollout
    for (int64_t t = 0; t < 200; ++t) {
      if (starts[t][i] == 1.0f) {
        for (int k = 144; k < 149; ++k) EXPECT_EQ(in[t][i][k], 0.0f) << t;
        trial_sum = 0.0;
        whole_trial = true;
      } else if (t > 0) {
        EXPECT_EQ(in[t][i][144], rewards[t - 1][i]) << t;
        for (int a = 0; a < 3; ++a) {
          EXPECT_EQ(in[t][i][146 + a], a == actions[t - 1][i] ? 1.0f : 0.0f) << t;
        }
        // done = 1 exactly when the step began an episode: the home image follows it.
        EXPECT_TRUE(in[t][i][145] == 0.0f || in[t][i][145] == 1.0f);
      }
      trial_sum += rewards[t][i];
      if (continues[t][i] == 0.0f) {
        ++trial_ends;
        if (t + 1 < 200) {
          EXPECT_EQ(starts[t + 1][i], 1.0f) << t;
        }
        if (whole_trial) {
          // One of the recorded trial rewards is this one (the rollout stores float rewards).
          bool found = false;
          for (double v : it.trial_rewards)
            found = found || std::abs(v - trial_sum) < 1e-5;  // float rewards
          EXPECT_TRUE(found) << trial_sum;
        }
      }
    }
  }
  EXPECT_EQ(trial_ends, static_cast<int>(it.trial_rewards.size()));
  EXPECT_GT(trial_ends, 0);  // 200 steps hold at least one 10-episode trial (≤ 7 steps each)
  EXPECT_EQ(it.env_steps, 3 * 200);
}

TEST(Rl2Baseline, ObservationOnlyInputAndTheSameSeedGivesTheSameRun) {
  Rl2Trainer a("ctgraph", PennaD2(), SmallRl2(false), 9);
  Rl2Trainer b("ctgraph", PennaD2(), SmallRl2(false), 9);
  EXPECT_EQ(a.input_size(), 144);
  for (int k = 0; k < 2; ++k) {
    const Rl2Iteration x = a.Iterate(), y = b.Iterate();
    EXPECT_EQ(x.trial_rewards, y.trial_rewards);
    EXPECT_EQ(x.episodes, y.episodes);
    EXPECT_TRUE(torch::equal(a.rollout().actions, b.rollout().actions));
  }
  for (size_t i = 0; i < a.net()->parameters().size(); ++i) {
    EXPECT_TRUE(torch::equal(a.net()->parameters()[i], b.net()->parameters()[i]));
  }
  Rl2Trainer c("ctgraph", PennaD2(), SmallRl2(false), 10);
  c.Iterate();
  EXPECT_FALSE(torch::equal(a.rollout().actions, c.rollout().actions) &&
               torch::equal(a.net()->parameters()[0], c.net()->parameters()[0]));
}

TEST(TrialAdaptation, PlaysEveryEpisodeOfEveryTrialDeterministically) {
  for (const char* algorithm : {"cavia", "maml"}) {
    Json tree = {
        {"env", "ctgraph"},
        {"env_config", PennaD2()},
        {"algorithm", algorithm},
        {"policy",
         {{"context_size", std::string(algorithm) == "cavia" ? 5 : 0}, {"hidden_size", 16}}}};
    const metarl::MetaRlConfig config = metarl::MetaRlSchema().Parse(tree);
    metarl::MetaRlRun run(config, metarl::PolicyKind::kSpn, 3);
    TrialAdaptationOptions o;
    o.algorithm = metarl::ParseMetaAlgorithm(algorithm);
    o.fast_lr = config.fast_lr;
    o.adapt_every = 5;
    o.max_trials = 2;
    o.episodes = 20;
    TrialAdaptationEvaluator evaluator(run.layout(), metarl::MakeEnvironmentFactory(config), o);
    EXPECT_EQ(evaluator.num_goals(), 4);
    const std::vector<evolution::Trial> trials = {{{0, 3}, {8}}, {{2, 1}, {12}}};
    const TrialEvaluation x = evaluator.Run(run.state().theta, trials, 1);
    const TrialEvaluation y = evaluator.Run(run.state().theta, trials, 1);
    ASSERT_EQ(x.episode_reward.size(), 20u);
    EXPECT_EQ(x.trial_rewards, y.trial_rewards);
    EXPECT_EQ(x.episode_reward, y.episode_reward);
    // Mean trial reward = Σ over episodes of the per-episode mean over trials.
    double sum = 0.0;
    for (double v : x.episode_reward) {
      EXPECT_GE(v, -0.4 - 1e-6);
      EXPECT_LE(v, 1.0);
      sum += v;
    }
    EXPECT_NEAR(x.mean_trial_reward, sum, 1e-9);
    EXPECT_GE(x.env_steps, 2 * 2 * 20);  // ≥ 2 steps per episode (home → wait → crash)
    // A block length that does not divide the trial is refused.
    o.adapt_every = 7;
    EXPECT_THROW(TrialAdaptationEvaluator(run.layout(), metarl::MakeEnvironmentFactory(config), o),
                 std::exception);
  }
}

TEST(PennaCompareConfig, BuiltInResolvesAndBadKeysAreNamed) {
  const std::string root = std::string(NEUROMOD_SOURCE_DIR) + "/configs";
  const Json config = LoadYamlFile(root + "/experiments/penna-compare-ct-d2.yaml");
  const Json resolved = ResolvePennaCompare(config, root);
  EXPECT_EQ(resolved["penna"]["population"], 600);
  EXPECT_EQ(resolved["penna"]["episodes"], 100);
  EXPECT_EQ(resolved["maml"]["algorithm"], "maml");
  EXPECT_EQ(resolved["cavia"]["policy"]["context_size"], 5);
  EXPECT_TRUE(resolved["maml"]["env_config"].is_object());
  Json bad = config;
  bad["rl2"]["bogus"] = 1;
  EXPECT_THROW(ResolvePennaCompare(bad, root), ConfigError);
  bad = config;
  bad["maml"]["iterations"] = -1;
  try {
    ResolvePennaCompare(bad, root);
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("maml"), std::string::npos) << e.what();
  }
  bad = config;
  bad["methods"] = Json::array({"ppo"});
  EXPECT_THROW(ResolvePennaCompare(bad, root), ConfigError);
}

}  // namespace penna_compare_test
}  // namespace
}  // namespace neuromod::systems::penna
