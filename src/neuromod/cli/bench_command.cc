// `neuromod bench env|ppo`: throughput figures (steps per second) measured in-process.
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>

#include "neuromod/cli/cli_util.h"
#include "neuromod/cli/commands.h"
#include "neuromod/core/config_io.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/random_actions.h"
#include "neuromod/env/registry.h"
#include "neuromod/env/vector_env.h"
#include "neuromod/lifelong/agent.h"
#include "neuromod/nn/runtime.h"

namespace neuromod::cli {
namespace {
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Steps a single copy with random actions (4096 drawn beforehand, discrete or continuous) for
// about `budget` seconds.
double SingleStepsPerSecond(env::Environment& e, double budget) {
  std::vector<std::byte> obs(e.observation_space().bytes());
  std::vector<int64_t> discrete;
  std::vector<float> continuous;
  env::RandomActions random(e.action_space(), 1);
  random.Fill(4096, discrete, continuous);
  const size_t dim =
      e.action_space().is_discrete() ? 0 : static_cast<size_t>(e.action_space().numel());
  auto action = [&](int64_t k) {
    const size_t i = static_cast<size_t>(k & 4095);
    return dim == 0
               ? env::Action::Discrete(discrete[i])
               : env::Action::Continuous(std::span<const float>(continuous).subspan(i * dim, dim));
  };
  e.Reset(0, obs);
  int64_t steps = 0;
  const auto t0 = Clock::now();
  double elapsed = 0;
  while (elapsed < budget) {
    for (int i = 0; i < 10000; ++i) {
      if (e.Step(action(steps), obs).done()) e.Reset(obs);
      ++steps;
    }
    elapsed = Seconds(t0);
  }
  return static_cast<double>(steps) / elapsed;
}

double VectorStepsPerSecond(const std::string& name, const Json& config, int copies,
                            double budget) {
  std::vector<std::unique_ptr<env::Environment>> envs;
  for (int i = 0; i < copies; ++i) envs.push_back(env::MakeEnvironment(name, config));
  env::VectorEnv vec(std::move(envs));
  vec.Reset(0);
  env::RandomActions random(vec.single_action_space(), 2);
  std::vector<int64_t> discrete;
  std::vector<float> continuous;
  int64_t steps = 0;
  const auto t0 = Clock::now();
  double elapsed = 0;
  while (elapsed < budget) {
    for (int i = 0; i < 100; ++i) {
      vec.Step(random.Fill(copies, discrete, continuous));
      steps += copies;
    }
    elapsed = Seconds(t0);
  }
  return static_cast<double>(steps) / elapsed;
}

int BenchEnv(const std::string& only, double budget) {
  std::cout << "| environment | config | mode | steps/s |\n|---|---|---|---|\n";
  for (const auto& [name, type] : env::EnvironmentRegistry::Global().entries()) {
    if (!only.empty() && only != name) continue;
    std::vector<std::pair<std::string, Json>> configs = {{"default", Json::object()}};
    if (name == "ctgraph") configs.push_back({"onehot", Json{{"observation", "onehot"}}});
    for (const auto& [label, config] : configs) {
      auto e = type.factory(config);
      std::cout << "| " << name << " | " << label << " | single | " << std::fixed
                << std::setprecision(0) << SingleStepsPerSecond(*e, budget) << " |\n";
      for (int copies : {4, 64}) {
        std::cout << "| " << name << " | " << label << " | vector x" << copies << " | "
                  << VectorStepsPerSecond(name, config, copies, budget) << " |\n";
      }
    }
  }
  return 0;
}

int BenchAgent(const std::string& method, const std::string& env_name, const Json& env_config,
               int iterations, int workers) {
  nn::SetTorchThreads(1);
  std::vector<std::unique_ptr<env::Environment>> envs;
  for (int i = 0; i < workers; ++i) envs.push_back(env::MakeEnvironment(env_name, env_config));
  env::VectorEnv vec(std::move(envs));
  lifelong::AgentContext context;
  context.observation_space = vec.single_observation_space();
  context.action_space = vec.single_action_space();
  context.num_tasks = 8;
  context.label_dim = 8;
  const auto& type = lifelong::MethodRegistry::Global().Get(method, "method");
  auto agent = type.factory(type.default_config ? type.default_config() : Json::object(), context);
  agent->BeginTask({0, 0});
  vec.Reset(0);
  agent->TrainIteration(vec);  // warm-up
  lifelong::IterationStats total;
  const auto t0 = Clock::now();
  for (int i = 0; i < iterations; ++i) {
    const auto s = agent->TrainIteration(vec);
    total.env_steps += s.env_steps;
    total.seconds_env += s.seconds_env;
    total.seconds_inference += s.seconds_inference;
    total.seconds_update += s.seconds_update;
  }
  const double wall = Seconds(t0);
  // Greedy evaluation cost: 10 episodes, batched.
  std::vector<std::unique_ptr<env::Environment>> eval_envs;
  for (int i = 0; i < 10; ++i) eval_envs.push_back(env::MakeEnvironment(env_name, env_config));
  env::VectorEnv eval(std::move(eval_envs));
  std::vector<int64_t> actions(10);
  const auto e0 = Clock::now();
  int eval_calls = 0;
  for (int rep = 0; rep < 50; ++rep) {
    agent->SelectTask({0, 0});
    eval.Reset(static_cast<uint64_t>(rep));
    for (int t = 0; t < 20; ++t) {
      agent->ActGreedy(eval.observations(), 10, actions);
      eval.Step(actions);
    }
    ++eval_calls;
  }
  const double eval_seconds = Seconds(e0) / eval_calls;
  std::cout << std::fixed << std::setprecision(3);
  std::cout << "method " << method << " on " << env_name << ", " << workers << " workers, "
            << iterations << " iterations, 1 compute thread\n";
  std::cout << "  env steps/s (training, wall):  " << std::setprecision(0) << total.env_steps / wall
            << "\n"
            << std::setprecision(3);
  std::cout << "  ms per iteration:              " << 1000 * wall / iterations << "\n";
  std::cout << "    env stepping:                " << 1000 * total.seconds_env / iterations << "\n";
  std::cout << "    rollout inference:           " << 1000 * total.seconds_inference / iterations
            << "\n";
  std::cout << "    update:                      " << 1000 * total.seconds_update / iterations
            << "\n";
  std::cout << "  ms per evaluation of 1 task (10 greedy episodes of 20 steps, batched): "
            << 1000 * eval_seconds << "\n";
  return 0;
}

}  // namespace

int BenchCommand(const Args& args) {
  CLI::App app("Throughput figures.", "bench");
  std::string what = "env", env_name, method = "mask-blc", config_path;
  double seconds = 1.0;
  int iterations = 50, workers = 4;
  app.add_option("what", what, "env | ppo")->check(CLI::IsMember({"env", "ppo"}));
  app.add_option("--env", env_name, "only this environment (bench env); environment (bench ppo)");
  app.add_option("--seconds", seconds, "time budget per figure (bench env)")
      ->check(CLI::Range(0.01, 60.0));
  app.add_option("--method", method, "method to time (bench ppo)");
  app.add_option("--iterations", iterations, "PPO iterations to time (bench ppo)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--workers", workers, "environment copies (bench ppo)")->check(CLI::Range(1, 256));
  app.add_option("--config", config_path, "environment config file (bench ppo)");
  if (int code = ParseOrExitCode(app, args); code >= 0) return code;
  // CLI11's Range lets NaN through (every comparison with it is false).
  if (!std::isfinite(seconds) || seconds < 0.01 || seconds > 60.0) {
    throw UsageError("--seconds: value " + std::to_string(seconds) +
                     " is not allowed; expected a number in [0.01, 60]");
  }
  if (!env_name.empty()) env::EnvironmentRegistry::Global().Get(env_name, "environment");
  if (what == "env") return BenchEnv(env_name, seconds);
  Json config = config_path.empty() ? Json::object() : LoadYamlFile(config_path);
  return BenchAgent(method, env_name.empty() ? "ctgraph" : env_name, config, iterations, workers);
}

}  // namespace neuromod::cli
