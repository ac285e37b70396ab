#include "neuromod/systems/metarl/metarl_run.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "testing/metarl_fixtures.h"

namespace neuromod::metarl {
namespace {
namespace metarl_run_test {

MetaRlConfig SmallCtConfig() { return testing::SmallCtMetaRlConfig(); }

TEST(MetaRlConfig, DefaultsAndBadValuesNameTheKey) {
  const MetaRlConfig d = MetaRlSchema().Parse(Json::object());
  EXPECT_EQ(d.iterations, 501);
  EXPECT_EQ(d.fast_lr, 0.5);
  EXPECT_EQ(d.trpo.cg_damping, 1e-5);
  EXPECT_EQ(d.policy.gate, "hard");
  auto expect_error = [](const std::string& yaml, const std::string& key) {
    try {
      MetaRlSchema().Parse(ParseYaml(yaml));
      ADD_FAILURE() << "no error for " << yaml;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  expect_error("policy: {hidden_size: -5}", "policy.hidden_size");
  expect_error("policy: {gate: strict}", "policy.gate");
  expect_error("algorithm: reptile", "algorithm");
  expect_error("batch: 0", "batch");
  expect_error("policy: {context_size: 0}", "policy.context_size");
  expect_error("trpo: {max_kll: 1}", "max_kll");
  EXPECT_NO_THROW(MetaRlSchema().Parse(ParseYaml("algorithm: maml\npolicy: {context_size: 0}")));
}

TEST(MetaRlRun, ResumingFromAStateRepeatsTheUninterruptedRun) {
  const MetaRlConfig config = SmallCtConfig();
  std::vector<int64_t> tests_a;
  std::vector<double> returns_a;
  MetaRlRun a(config, PolicyKind::kNpn, 5);
  EXPECT_EQ(a.spec().obs_dim, 17);
  EXPECT_EQ(a.spec().context_dim, 2);
  int checkpoints = 0;
  MetaRlState saved;
  a.Train(6, {.iteration = {},
              .meta_test =
                  [&](int64_t it, const MetaTestResult& r, double) {
                    tests_a.push_back(it);
                    returns_a.push_back(r.mean_return.back());
                  },
              .checkpoint =
                  [&](const MetaRlState& s) {
                    ++checkpoints;
                    if (s.next_iteration == 3) saved = s;
                  }});
  EXPECT_EQ(tests_a, (std::vector<int64_t>{0, 2, 4}));
  EXPECT_EQ(checkpoints, 2);  // after iterations 2 and 5
  ASSERT_EQ(saved.next_iteration, 3);
  MetaRlRun b(config, PolicyKind::kNpn, 5);
  b.Restore(saved);
  std::vector<double> returns_b;
  b.Train(6, {.iteration = {},
              .meta_test = [&](int64_t, const MetaTestResult& r,
                               double) { returns_b.push_back(r.mean_return.back()); },
              .checkpoint = {}});
  EXPECT_EQ(b.state().theta, a.state().theta);  // bit for bit
  EXPECT_EQ(returns_b, std::vector<double>(returns_a.begin() + 2, returns_a.end()));
  EXPECT_EQ(b.state().best_iteration, a.state().best_iteration);
  EXPECT_EQ(a.state().best_theta.size(), a.state().theta.size());
  // Another seed trains differently; the size-matched controls resolve from the same config.
  MetaRlRun c(config, PolicyKind::kNpn, 6);
  c.Train(1, {});
  MetaRlRun d(config, PolicyKind::kNpn, 5);
  d.Train(1, {});
  EXPECT_NE(c.state().theta, d.state().theta);
  MetaRlRun wide(config, PolicyKind::kSpnWide, 5);
  EXPECT_GE(wide.num_parameters(), a.num_parameters());
  EXPECT_EQ(wide.spec().nm_size, 0);
}

TEST(MetaRlRun, AnalysisUsesEveryLeaf) {
  const MetaRlConfig config = SmallCtConfig();
  MetaRlRun run(config, PolicyKind::kNpn, 1);
  const auto sim = run.Analyse(run.state().theta, 3);
  EXPECT_EQ(sim.tasks, 4);
  EXPECT_EQ(sim.updates, 5);
  EXPECT_EQ(sim.kinds.size(), 3u);
}

TEST(MetaRlRun, NonFiniteParametersStopTrainingNamingTheIteration) {
  const MetaRlConfig config = SmallCtConfig();
  MetaRlRun run(config, PolicyKind::kSpn, 2);
  run.Train(1, {});
  MetaRlState poisoned = run.state();
  poisoned.theta[0] = std::numeric_limits<float>::quiet_NaN();
  run.Restore(poisoned);
  // A NaN parameter makes every loss NaN: TRPO accepts no step and restores it, and the check
  // after the iteration stops the run before the NaN reaches a checkpoint.
  int checkpoints = 0;
  try {
    run.Train(6, {.iteration = {}, .meta_test = {}, .checkpoint = [&](const MetaRlState&) {
                    ++checkpoints;
                  }});
    ADD_FAILURE() << "no error";
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite policy parameters after iteration 1"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(checkpoints, 0);
  EXPECT_EQ(run.state().next_iteration, 1);  // not advanced past the failed iteration
}

}  // namespace metarl_run_test
}  // namespace
}  // namespace neuromod::metarl
