// The meta-RL environments, task families, the batched sampler and the meta-test procedure.
#include "neuromod/systems/metarl/cavia/sampler.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "neuromod/core/config_io.h"
#include "neuromod/env/registry.h"
#include "neuromod/envs/ctgraph/ctgraph.h"
#include "neuromod/envs/nav2d/nav2d.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/systems/metarl/cavia/engine_policy.h"
#include "neuromod/systems/metarl/cavia/meta_tester.h"
#include "neuromod/systems/metarl/cavia/meta_trainer.h"
#include "neuromod/systems/metarl/cavia/policy.h"
#include "neuromod/systems/metarl/cavia/representations.h"

namespace neuromod::metarl {
namespace {
namespace sampler_test {

Json CtConfig(const std::string& name) {
  return LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/ctgraph/" + name + ".yaml");
}

// dlpbc/nm-metarl e90252a CT-graph meta-tasks (docs/metarl.md, "Reference facts used"): observation
// sizes nr_of_images + 1, Discrete(B + 1), B^D leaves, returns 1 (goal leaf), 0 (other leaf), −0.01
// (crash), successful episodes 2D + 3 steps, one-hot 254 (÷255 by the policy), the reward cue 254·R
// in the last element at the graph end.
TEST(MetaRlEnvironments, CtGraphConfigsMatchTheReferenceTables) {
  struct Expect {
    std::string config;
    int depth, branching, obs;
  };
  for (const Expect& e : {Expect{"metarl_d2", 2, 2, 17}, Expect{"metarl_d2_b3", 2, 3, 29},
                          Expect{"metarl_d3", 3, 2, 33}, Expect{"metarl_d4", 4, 2, 65}}) {
    SCOPED_TRACE(e.config);
    auto env_ptr = env::MakeEnvironment("ctgraph", CtConfig(e.config));
    auto& env = dynamic_cast<envs::ctgraph::CTGraph&>(*env_ptr);
    EXPECT_EQ(env.observation_space().shape, (std::vector<int64_t>{e.obs}));
    EXPECT_EQ(env.action_space().n, e.branching + 1);
    const int64_t leaves = static_cast<int64_t>(std::pow(e.branching, e.depth));
    EXPECT_EQ(env.num_leaves(), leaves);
    std::vector<uint8_t> obs(static_cast<size_t>(e.obs));
    auto step = [&](int64_t a) { return env.Step(env::Action::Discrete(a), env::AsBytes(obs)); };
    std::set<std::string> seen;  // distinct observations along the goal paths (b = 2)
    for (int64_t goal = 0; goal < leaves; ++goal) {
      env.SetGoal(goal);
      for (int64_t leaf = 0; leaf < leaves; ++leaf) {
        env.Reset(env::AsBytes(obs));
        int active = 0;
        for (uint8_t v : obs) active += v == 254 ? 1 : (v == 0 ? 0 : 100);
        EXPECT_EQ(active, 1);  // one-hot 254
        double ret = 0;
        int steps = 0;
        env::StepResult s;
        for (int64_t a : env.OptimalActions(leaf)) {
          s = step(a);
          ret += s.reward;
          ++steps;
          if (env.state_name() == "end") {
            EXPECT_EQ(obs.back(), leaf == goal ? 254 : 0);  // the reward cue
          } else if (e.branching == 2 && goal == 0) {
            seen.insert(std::string(obs.begin(), obs.end()));
          }
        }
        EXPECT_TRUE(s.terminated);
        EXPECT_EQ(steps, 2 * e.depth + 3);
        EXPECT_DOUBLE_EQ(ret, leaf == goal ? 1.0 : 0.0);
      }
    }
    if (e.branching == 2) {
      // home, 2^(k) wait and decision nodes per level, leaves: every node has its own image
      // (the reset after the leaf shows home again, already counted).
      const auto nodes = static_cast<size_t>(1 + (std::pow(2, e.depth + 1) - 1) +
                                             (std::pow(2, e.depth) - 1) + leaves);
      EXPECT_EQ(seen.size(), nodes - static_cast<size_t>(leaves));
    }
    // Crashes: a branch action in the first wait state, and wait (0) at a decision point.
    env.Reset(env::AsBytes(obs));
    step(1);  // home → wait
    auto crash = step(1);
    EXPECT_TRUE(crash.terminated);
    EXPECT_DOUBLE_EQ(crash.reward, -0.01);
    env.Reset(env::AsBytes(obs));
    step(0);
    step(0);  // wait → decision
    crash = step(0);
    EXPECT_TRUE(crash.terminated);
    EXPECT_DOUBLE_EQ(crash.reward, -0.01);
  }
}

MlpSpec NavSpec() {
  MlpSpec s;
  s.obs_dim = 2;
  s.context_dim = 2;
  s.hidden = {8, 8};
  s.nm_size = 2;
  s.head = HeadKind::kGaussian;
  s.action_dim = 2;
  return s;
}

std::vector<float> Theta(const MlpSpec& spec, uint64_t seed) {
  MetaPolicy policy(spec, at::make_generator<at::CPUGeneratorImpl>(seed));
  std::vector<float> theta(static_cast<size_t>(policy->num_parameters()));
  policy->CopyParametersTo(theta.data());
  return theta;
}

TEST(TrajectorySampler, PadsMasksAndStoresUnclippedActions) {
  const EnvironmentFactory make = [] {
    return env::MakeEnvironment("nav2d", Json{{"max_episode_steps", 15}});
  };
  env::VectorEnv envs = MakeVectorEnv(make, 6);
  auto family = MakeTaskFamily(envs.env(0));
  Rng rng(3);
  const auto tasks = family->Sample(2, rng);
  for (int i = 0; i < 6; ++i) family->Apply(tasks[static_cast<size_t>(i / 3)], envs.env(i));
  const MlpLayout layout(NavSpec());
  const auto theta = Theta(NavSpec(), 1);
  EnginePolicy policy(layout, envs.single_observation_space(), envs.single_action_space(), 7);
  policy.SetSharedParameters(theta.data());
  const std::vector<float> contexts{0.0f, 0.0f, 0.5f, -0.5f};
  policy.SetContexts(contexts);
  TrajectorySampler sampler(envs, 3);
  std::vector<TaskRollouts> out;
  sampler.Sample(policy, 2, 11, env::ActMode::kSample, out);
  ASSERT_EQ(out.size(), 2u);
  bool outside = false;
  for (size_t task = 0; task < 2; ++task) {
    const TaskRollouts& r = out[task];
    EXPECT_EQ(r.batch, 3);
    EXPECT_LE(r.steps, 15);
    for (int64_t b = 0; b < 3; ++b) {
      const int64_t len = r.lengths[static_cast<size_t>(b)];
      ASSERT_GT(len, 0);
      // Replay the stored (unclipped) actions on a fresh copy: same rewards, same return.
      auto env = make();
      family->Apply(tasks[task], *env);
      std::vector<float> obs(2);
      env->Reset(env::AsBytes(obs));
      double ret = 0;
      for (int64_t t = 0; t < r.steps; ++t) {
        const auto i = static_cast<size_t>(t * 3 + b);
        if (t >= len) {
          EXPECT_EQ(r.mask[i], 0.0f);
          EXPECT_EQ(r.rewards[i], 0.0f);
          EXPECT_EQ(r.observations[2 * i], 0.0f);
          continue;
        }
        EXPECT_EQ(r.mask[i], 1.0f);
        EXPECT_EQ(r.observations[2 * i], obs[0]);
        EXPECT_EQ(r.observations[2 * i + 1], obs[1]);
        const float a[2] = {r.actions[2 * i], r.actions[2 * i + 1]};
        outside = outside || std::abs(a[0]) > 0.1f || std::abs(a[1]) > 0.1f;
        const auto s = env->Step(env::Action::Continuous(a), env::AsBytes(obs));
        EXPECT_FLOAT_EQ(r.rewards[i], static_cast<float>(s.reward));
        ret += r.rewards[i];
        EXPECT_EQ(s.done(), t + 1 == len);
      }
      EXPECT_DOUBLE_EQ(r.returns[static_cast<size_t>(b)], ret);
    }
  }
  EXPECT_TRUE(outside);  // σ = 1: most sampled actions exceed the ±0.1 clip
}

TEST(TaskFamilies, DrawFromTheReferenceDistributions) {
  const auto nav = env::MakeEnvironment("nav2d", Json::object());
  const auto nav_tasks = MakeTaskFamily(*nav);
  Rng a(5), b(5);
  const auto goals = nav_tasks->Sample(200, a);
  EXPECT_EQ(goals, nav_tasks->Sample(200, b));
  double lo = 1, hi = -1;
  for (const auto& g : goals) {
    for (double v : g.values) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  EXPECT_GE(lo, -0.5);
  EXPECT_LT(hi, 0.5);
  EXPECT_LT(lo, -0.45);
  EXPECT_GT(hi, 0.45);
  EXPECT_TRUE(nav_tasks->Success(-3.0, true));
  EXPECT_FALSE(nav_tasks->Success(-3.0, false));
  const auto ct = env::MakeEnvironment("ctgraph", CtConfig("metarl_d3"));
  const auto leaves = MakeTaskFamily(*ct);
  std::set<double> drawn;
  for (const auto& t : leaves->Sample(400, a)) drawn.insert(t.values[0]);
  EXPECT_EQ(drawn.size(), 8u);  // every leaf, with replacement
  EXPECT_EQ(*drawn.begin(), 0.0);
  EXPECT_EQ(*drawn.rbegin(), 7.0);
  EXPECT_EQ(leaves->AnalysisTasks(0, a).size(), 8u);
  EXPECT_TRUE(leaves->Success(1.0, true));
  EXPECT_FALSE(leaves->Success(-0.01, true));
  EXPECT_THROW(MakeTaskFamily(*env::MakeEnvironment("minigrid", Json::object())), UsageError);
}

TEST(MetaTest, FourUpdatesAccumulateTheContextAndAreDeterministic) {
  const EnvironmentFactory make = [] {
    return env::MakeEnvironment("nav2d", Json{{"max_episode_steps", 10}});
  };
  MetaTestOptions options;
  options.num_tasks = 3;
  options.batch = 4;
  options.keep_rollouts = true;
  const MlpLayout layout(NavSpec());
  const auto theta = Theta(NavSpec(), 2);
  MetaTester tester(layout, make, options);
  const auto r1 = tester.Run(theta, 21);
  const auto r2 = tester.Run(theta, 21);
  ASSERT_EQ(r1.mean_return.size(), 5u);
  ASSERT_EQ(r1.contexts.size(), 5u);
  EXPECT_EQ(r1.mean_return, r2.mean_return);
  EXPECT_EQ(r1.contexts, r2.contexts);
  for (float c : r1.contexts[0]) EXPECT_EQ(c, 0.0f);
  for (int k = 1; k < 5; ++k) EXPECT_NE(r1.contexts[k], r1.contexts[k - 1]) << k;
  EXPECT_EQ(r1.task_returns[0].size(), 3u);
  EXPECT_GT(r1.reference_ci[0], 0.0);
  EXPECT_NE(tester.Run(theta, 22).mean_return, r1.mean_return);
}

TEST(MetaTrainer, SameSeedSameParameters) {
  const EnvironmentFactory make = [] {
    return env::MakeEnvironment("ctgraph", CtConfig("metarl_d2"));
  };
  MlpSpec spec;
  spec.obs_dim = 17;
  spec.context_dim = 3;
  spec.hidden = {16, 16};
  spec.nm_size = 4;
  spec.action_dim = 3;
  MetaTrainerOptions options;
  options.meta_batch = 4;
  options.batch = 5;
  const MlpLayout layout(spec);
  MetaTrainer a(layout, Theta(spec, 3), make, options, 9),
      b(layout, Theta(spec, 3), make, options, 9);
  for (int it = 0; it < 2; ++it) {
    const auto sa = a.Iterate(it), sb = b.Iterate(it);
    EXPECT_EQ(sa.pre_return, sb.pre_return);
    EXPECT_EQ(sa.trpo.new_loss, sb.trpo.new_loss);
  }
  EXPECT_TRUE(std::equal(a.theta().begin(), a.theta().end(), b.theta().begin()));
  MetaTrainer c(layout, Theta(spec, 3), make, options, 10);
  c.Iterate(0);
  c.Iterate(1);
  EXPECT_FALSE(std::equal(a.theta().begin(), a.theta().end(), c.theta().begin()));
}

}  // namespace sampler_test
}  // namespace
}  // namespace neuromod::metarl

namespace neuromod::metarl {
namespace {
namespace sampler_test {

TEST(Representations, CkaMatricesPerUpdateLayerAndActivity) {
  const EnvironmentFactory make = [] {
    return env::MakeEnvironment("ctgraph", CtConfig("metarl_d2"));
  };
  MlpSpec spec;
  spec.obs_dim = 17;
  spec.context_dim = 3;
  spec.hidden = {12, 10};
  spec.nm_size = 3;
  spec.action_dim = 3;
  const MlpLayout layout(spec);
  MetaTestOptions options;
  options.num_tasks = 4;
  options.batch = 6;
  options.updates = 2;
  options.keep_rollouts = true;
  MetaTester tester(layout, make, options);
  Rng rng(1);
  const auto tasks = tester.task_family().AnalysisTasks(0, rng);
  ASSERT_EQ(tasks.size(), 4u);
  const auto theta = Theta(spec, 5);
  const auto result = tester.Run(theta, tasks, 3);
  const auto sim = AnalyseRepresentations(layout, theta, result, 4);
  EXPECT_EQ(sim.updates, 3);
  EXPECT_EQ(sim.layers, 2);
  EXPECT_EQ(sim.kinds, (std::vector<std::string>{"output", "modulators", "gate"}));
  for (int64_t k = 0; k < 3; ++k) {
    for (int64_t l = 0; l < 2; ++l) {
      for (size_t kind = 0; kind < 3; ++kind) {
        const auto& m = sim.Matrix(k, l, kind);
        ASSERT_EQ(m.size(), 16u);
        for (size_t i = 0; i < 4; ++i) {
          if (!std::isnan(m[i * 4 + i])) {
            EXPECT_NEAR(m[i * 4 + i], 1.0, 1e-9);
          }
          for (size_t j = 0; j < 4; ++j) {
            if (std::isnan(m[i * 4 + j])) continue;
            EXPECT_GE(m[i * 4 + j], -1e-9);
            EXPECT_LE(m[i * 4 + j], 1.0 + 1e-9);
          }
        }
      }
    }
  }
  // Before any update every task runs the same policy on the same start state: the first step's
  // representations coincide, so the tasks are similar (not all rows, as trajectories diverge).
  const auto& first = sim.Matrix(0, 0, 0);
  EXPECT_GT(first[1], 0.3);
  EXPECT_TRUE(sim.ToJson().contains("cka"));
}

}  // namespace sampler_test
}  // namespace
}  // namespace neuromod::metarl
