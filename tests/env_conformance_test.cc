// The conformance suite every registered environment passes (OpenSpiel's basic_tests, EnvPool's
// deterministic check): reset/step contract, spaces respected, determinism, auto-reset in the
// vectorised form, bad actions rejected with a clear error, and checkpoint round trips. It runs
// on each environment's default config and on every config it ships under configs/envs/<name>/.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/random_actions.h"
#include "neuromod/env/registry.h"
#include "neuromod/env/vector_env.h"

namespace neuromod::env {
namespace {
namespace env_conformance_test {

struct Case {
  std::string env_name;
  std::string config_name;  // "default" or a shipped file
  Json config;
};

std::vector<Case> AllCases() {
  std::vector<Case> cases;
  for (const auto& [name, type] : EnvironmentRegistry::Global().entries()) {
    cases.push_back({name, "default", Json::object()});
    for (const auto& file : type.shipped_configs) {
      const std::string path =
          std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/" + name + "/" + file;
      cases.push_back({name, file, LoadYamlFile(path)});
    }
  }
  return cases;
}

std::string CaseName(const ::testing::TestParamInfo<Case>& info) {
  std::string s = info.param.env_name + "_" + info.param.config_name;
  for (auto& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return s;
}

class EnvConformance : public ::testing::TestWithParam<Case> {
 protected:
  std::unique_ptr<Environment> Make() const {
    return MakeEnvironment(GetParam().env_name, GetParam().config);
  }
};

void ExpectWithinSpace(const Space& space, std::span<const std::byte> obs) {
  ASSERT_EQ(obs.size(), space.bytes());
  for (int64_t i = 0; i < space.numel(); ++i) {
    double v;
    if (space.dtype == DType::kUInt8) {
      v = static_cast<double>(static_cast<uint8_t>(obs[static_cast<size_t>(i)]));
    } else {
      float f;
      std::memcpy(&f, obs.data() + 4 * i, 4);
      v = f;
      ASSERT_TRUE(std::isfinite(v));
    }
    ASSERT_GE(v, space.low_at(i)) << "element " << i;
    ASSERT_LE(v, space.high_at(i)) << "element " << i;
  }
}

struct Trajectory {
  std::vector<std::vector<std::byte>> observations;
  std::vector<double> rewards;
  std::vector<int> flags;
  std::vector<std::string> states;
  bool operator==(const Trajectory&) const = default;
};

// Random actions from a fixed stream; resets after an episode ends.
Trajectory Rollout(Environment& env, uint64_t seed, int steps, uint64_t action_seed) {
  Trajectory t;
  std::vector<std::byte> obs(env.observation_space().bytes());
  env.Reset(seed, obs);
  t.observations.push_back(obs);
  RandomActions actions(env.action_space(), action_seed);
  for (int i = 0; i < steps; ++i) {
    const StepResult r = env.Step(actions.Next(), obs);
    t.observations.push_back(obs);
    t.rewards.push_back(r.reward);
    t.flags.push_back(r.terminated * 2 + r.truncated);
    t.states.emplace_back(env.state_name());
    if (r.done()) {
      env.Reset(obs);
      t.observations.push_back(obs);
    }
  }
  return t;
}

TEST_P(EnvConformance, SpacesAreWellFormed) {
  auto env = Make();
  EXPECT_FALSE(env->name().empty());
  const Space& obs = env->observation_space();
  EXPECT_GT(obs.numel(), 0);
  EXPECT_LE(obs.min_low(), obs.max_high());
  const Space& act = env->action_space();
  const auto& type = EnvironmentRegistry::Global().Get(GetParam().env_name, "environment");
  if (type.action_kind == "discrete") {
    EXPECT_TRUE(act.is_discrete());
    EXPECT_GE(act.n, 2);
  } else {
    EXPECT_FALSE(act.is_discrete());
  }
  EXPECT_TRUE(env->Describe().is_object());
}

TEST_P(EnvConformance, ResetAndStepRespectSpaces) {
  auto env = Make();
  std::vector<std::byte> obs(env->observation_space().bytes());
  env->Reset(7, obs);
  ExpectWithinSpace(env->observation_space(), obs);
  RandomActions actions(env->action_space(), 1);
  int64_t episode_steps = 0;
  int episodes = 0;
  for (int i = 0; i < 3000; ++i) {
    const StepResult r = env->Step(actions.Next(), obs);
    ++episode_steps;
    ExpectWithinSpace(env->observation_space(), obs);
    ASSERT_TRUE(std::isfinite(r.reward));
    if (const auto limit = env->max_episode_steps()) {
      ASSERT_LE(episode_steps, *limit);
      if (episode_steps == *limit) {
        ASSERT_TRUE(r.done()) << "the time limit must end the episode";
      }
    }
    if (r.done()) {
      ++episodes;
      episode_steps = 0;
      env->Reset(obs);
      ExpectWithinSpace(env->observation_space(), obs);
    }
  }
  EXPECT_GT(episodes, 0) << "a random policy should end some episodes in 3000 steps";
}

TEST_P(EnvConformance, SameSeedGivesIdenticalTrajectory) {
  auto a = Make();
  auto b = Make();
  EXPECT_TRUE(Rollout(*a, 11, 500, 3) == Rollout(*b, 11, 500, 3));
  // Re-seeding the same instance reproduces it too.
  auto first = Rollout(*a, 5, 300, 9);
  auto again = Rollout(*a, 5, 300, 9);
  EXPECT_TRUE(first == again);
}

TEST_P(EnvConformance, BadActionsAreRejectedWithAClearError) {
  auto env = Make();
  std::vector<std::byte> obs(env->observation_space().bytes());
  env->Reset(0, obs);
  const Space& space = env->action_space();
  if (!space.is_discrete()) {
    // Box actions: a wrong number of values or a non-finite value is refused, naming the count.
    std::vector<float> wrong(static_cast<size_t>(space.numel()) + 1, 0.0f);
    try {
      env->Step(Action::Continuous(wrong), obs);
      FAIL() << "an action of " << wrong.size() << " values was accepted";
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find(std::to_string(wrong.size())), std::string::npos)
          << e.what();
    }
    std::vector<float> bad(static_cast<size_t>(space.numel()), 0.0f);
    bad.back() = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(env->Step(Action::Continuous(bad), obs), UsageError);
    return;
  }
  for (int64_t bad : {int64_t{-1}, env->action_space().n, int64_t{1} << 40}) {
    try {
      env->Step(Action::Discrete(bad), obs);
      FAIL() << "action " << bad << " was accepted";
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find(std::to_string(bad)), std::string::npos) << e.what();
    }
  }
}

TEST_P(EnvConformance, VectorFormAutoResetsAndMatchesSingleCopies) {
  constexpr int kCopies = 3;
  std::vector<std::unique_ptr<Environment>> envs;
  for (int i = 0; i < kCopies; ++i) envs.push_back(Make());
  const Space action_space = envs[0]->action_space();
  const auto dim = static_cast<size_t>(action_space.numel());
  VectorEnv vec(std::move(envs));
  // Reference: independent single copies, reset with the seeds VectorEnv derives.
  std::vector<std::unique_ptr<Environment>> singles;
  std::vector<std::vector<std::byte>> obs(kCopies);
  for (int i = 0; i < kCopies; ++i) {
    singles.push_back(Make());
    obs[i].resize(singles[i]->observation_space().bytes());
    singles[i]->Reset(DeriveSeed(42, static_cast<uint64_t>(i)), obs[i]);
  }
  vec.Reset(42);
  RandomActions random(action_space, 17);
  std::vector<int64_t> discrete;
  std::vector<float> continuous;
  int ended = 0;
  const size_t bytes = vec.observation_bytes();
  for (int step = 0; step < 2000; ++step) {
    const ActionBatch batch = random.Fill(kCopies, discrete, continuous);
    vec.Step(batch);
    for (int i = 0; i < kCopies; ++i) {
      const Action action =
          action_space.is_discrete()
              ? Action::Discrete(discrete[static_cast<size_t>(i)])
              : Action::Continuous(std::span<const float>(continuous).subspan(i * dim, dim));
      const StepResult r = singles[i]->Step(action, obs[i]);
      ASSERT_EQ(vec.rewards()[i], r.reward);
      ASSERT_EQ(vec.terminated()[i] != 0, r.terminated);
      ASSERT_EQ(vec.truncated()[i] != 0, r.truncated);
      if (r.done()) {
        ++ended;
        ASSERT_EQ(0,
                  std::memcmp(vec.final_observations().data() + i * bytes, obs[i].data(), bytes));
        ASSERT_GT(vec.episode_lengths()[i], 0);
        singles[i]->Reset(obs[i]);
      }
      ASSERT_EQ(0, std::memcmp(vec.observations().data() + i * bytes, obs[i].data(), bytes))
          << "copy " << i << " step " << step;
    }
  }
  EXPECT_GT(ended, 0);
}

TEST_P(EnvConformance, CheckpointRoundTripContinuesIdentically) {
  auto env = Make();
  std::vector<std::byte> obs(env->observation_space().bytes());
  env->Reset(3, obs);
  auto run = [&](Environment& e, RandomActions actions, int steps) {
    std::vector<std::byte> o(e.observation_space().bytes());
    Trajectory t;
    for (int i = 0; i < steps; ++i) {
      const StepResult r = e.Step(actions.Next(), o);
      t.observations.push_back(o);
      t.rewards.push_back(r.reward);
      t.flags.push_back(r.terminated * 2 + r.truncated);
      if (r.done()) e.Reset(o);
    }
    return t;
  };
  // Move into the middle of an episode first.
  RandomActions warmup(env->action_space(), 4);
  for (int i = 0; i < 2; ++i) {
    if (env->Step(warmup.Next(), obs).done()) env->Reset(obs);
  }
  const Json state = env->GetState();
  const RandomActions actions(env->action_space(), 5);
  const Trajectory expected = run(*env, actions, 400);
  auto restored = Make();
  restored->SetState(state);
  EXPECT_TRUE(run(*restored, actions, 400) == expected);
}

INSTANTIATE_TEST_SUITE_P(AllRegistered, EnvConformance, ::testing::ValuesIn(AllCases()), CaseName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(EnvConformance);

TEST(EnvRegistry, UnknownEnvironmentIsAUsageErrorListingTheRegisteredOnes) {
  try {
    MakeEnvironment("no-such-env");
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-env"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("registered"), std::string::npos);
  }
}

}  // namespace env_conformance_test
}  // namespace
}  // namespace neuromod::env
