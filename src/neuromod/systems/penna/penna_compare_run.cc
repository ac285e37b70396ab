// One method × seed of the penna-compare experiment (penna_compare.h): trains it and writes
// DIR/<method>/seed<k>/curve.csv and compare.json.
#include <chrono>
#include <filesystem>

#include "neuromod/core/error.h"
#include "neuromod/core/files.h"
#include "neuromod/core/rng.h"
#include "neuromod/core/timing.h"
#include "neuromod/evolution/communicator.h"
#include "neuromod/evolution/schedule.h"
#include "neuromod/experiment/interrupt.h"
#include "neuromod/metrics/statistics.h"
#include "neuromod/systems/metarl/metarl_run.h"
#include "neuromod/systems/penna/meta_trial_baseline.h"
#include "neuromod/systems/penna/penna_compare.h"
#include "neuromod/systems/penna/penna_run.h"
#include "neuromod/systems/penna/rl2_baseline.h"

namespace neuromod::systems::penna {
namespace {

namespace fs = std::filesystem;

// Seed streams of the baselines (PENN-A keeps its own: seed + k, penna_experiment.h).
enum : uint64_t {
  kMamlStream = 21,
  kCaviaStream = 22,
  kRl2Stream = 23,
  kRl2ExtraStream = 24,
  kEvalTrialsStream = 31,
  kEvalActionStream = 32
};

evolution::ScheduleOptions TrialProtocol(const PennaCompare& c, int trials, int num_goals) {
  evolution::ScheduleOptions s;
  s.trials = trials;
  s.episodes = c.episodes;
  s.tasks = c.tasks;
  s.num_goals = num_goals;
  s.rule = evolution::SwitchRule::kCtGraph;
  return s;
}

struct MethodResult {
  std::vector<CurvePoint> curve;
  int64_t env_steps = 0;
  int num_goals = 4;
  bool interrupted = false;
  Json details = Json::object();
};

MethodResult RunPenna(const PennaCompare& c, uint64_t seed, const std::string& dir, int threads) {
  const PennaExperiment e = ParsePennaExperiment(c.penna);
  PennaRunSpec spec;
  spec.experiment = &e;
  spec.seed = seed;
  spec.dir = dir;
  spec.threads = threads;
  spec.comm = &evolution::WorldCommunicator();
  const experiment::RunOutcomeLine line = ExecutePennaRun(spec);
  MethodResult out;
  if (line.status == experiment::RunStatus::kInterrupted) {
    out.interrupted = true;
    return out;
  }
  if (line.status != experiment::RunStatus::kCompleted) throw RuntimeFailure(line.message);
  int64_t episodes = 0;
  double seconds = 0.0;
  for (const GenerationRow& row : ReadGenerationsCsv(dir + "/generations.csv")) {
    episodes += row.episodes;
    seconds += row.seconds_wall;
    out.env_steps += row.steps;
    out.curve.push_back({episodes, row.best, seconds});
  }
  out.details = {{"population", e.population},
                 {"generations", e.generations},
                 {"trials", e.trials},
                 {"curve", "best individual's fitness per generation"}};
  return out;
}

MethodResult RunMeta(const PennaCompare& c, const std::string& method, uint64_t seed) {
  const bool maml = method == "maml";
  const metarl::MetaRlConfig config = metarl::MetaRlSchema().Parse(maml ? c.maml : c.cavia);
  const uint64_t run_seed = DeriveSeed(seed, maml ? kMamlStream : kCaviaStream);
  metarl::MetaRlRun run(config, metarl::PolicyKind::kSpn, run_seed);
  TrialAdaptationOptions options;
  options.algorithm = metarl::ParseMetaAlgorithm(config.algorithm);
  options.fast_lr = config.fast_lr;
  options.gamma = config.gamma;
  options.tau = config.tau;
  options.adapt_every = c.adapt_every;
  options.max_trials = c.eval_trials;
  options.episodes = c.episodes;
  TrialAdaptationEvaluator evaluator(run.layout(), metarl::MakeEnvironmentFactory(config), options);
  MethodResult out;
  out.num_goals = evaluator.num_goals();
  Rng trial_rng(DeriveSeed(run_seed, kEvalTrialsStream));
  const std::vector<evolution::Trial> trials = evolution::DrawSchedule(
      TrialProtocol(c, static_cast<int>(c.eval_trials), out.num_goals), trial_rng);
  const auto start = std::chrono::steady_clock::now();
  const int64_t episodes_per_iteration = config.meta_batch * config.batch * 2;
  std::vector<double> last_episode_curve;
  for (int64_t it = 0; it < config.iterations; ++it) {
    if (experiment::StopRequested()) {
      out.interrupted = true;
      return out;
    }
    metarl::MetaRlCallbacks callbacks;
    callbacks.iteration = [&](const metarl::IterationStats& stats, double) {
      out.env_steps += stats.env_steps;
    };
    run.Train(it + 1, callbacks);
    if (it % c.eval_every != 0 && it + 1 != config.iterations) continue;
    const TrialEvaluation eval = evaluator.Run(
        run.state().theta, trials,
        DeriveSeed(DeriveSeed(run_seed, kEvalActionStream), static_cast<uint64_t>(it)));
    out.curve.push_back(
        {(it + 1) * episodes_per_iteration, eval.mean_trial_reward, SecondsSince(start)});
    last_episode_curve = eval.episode_reward;
  }
  out.details = {{"algorithm", config.algorithm},
                 {"iterations", config.iterations},
                 {"episodes_per_iteration", episodes_per_iteration},
                 {"eval_trials", c.eval_trials},
                 {"adapt_every", c.adapt_every},
                 {"final_reward_per_episode_index", last_episode_curve},
                 {"curve", "mean trial reward with within-trial adaptation"}};
  return out;
}

MethodResult RunRl2(const PennaCompare& c, const std::string& method, uint64_t seed) {
  const bool extra = method == "rl2-extra";
  Rl2Options options;
  options.extra_input = extra;
  options.streams = c.rl2.streams;
  options.rollout_steps = c.rl2.rollout_steps;
  options.hidden_size = c.rl2.hidden_size;
  options.ppo = c.rl2.ppo;
  options.schedule = TrialProtocol(c, 1, 4);
  Rl2Trainer trainer("ctgraph", c.env_config, options,
                     DeriveSeed(seed, extra ? kRl2ExtraStream : kRl2Stream));
  MethodResult out;
  const auto start = std::chrono::steady_clock::now();
  std::vector<double> window;
  int64_t next_log = c.rl2.log_every;
  double entropy = 0.0, seconds_rollout = 0.0, seconds_update = 0.0;
  while (trainer.episodes() < c.rl2.episodes) {
    if (experiment::StopRequested()) {
      out.interrupted = true;
      return out;
    }
    const Rl2Iteration it = trainer.Iterate();
    out.env_steps += it.env_steps;
    entropy = it.update.entropy;
    seconds_rollout += it.seconds_rollout;
    seconds_update += it.seconds_update;
    if (!std::isfinite(it.update.policy_loss) || !std::isfinite(it.update.value_loss)) {
      throw RuntimeFailure("RL²: non-finite loss after " + std::to_string(trainer.episodes()) +
                           " episodes");
    }
    window.insert(window.end(), it.trial_rewards.begin(), it.trial_rewards.end());
    const bool last = trainer.episodes() >= c.rl2.episodes;
    if ((trainer.episodes() >= next_log || last) && !window.empty()) {
      out.curve.push_back({trainer.episodes(), metrics::Mean(window), SecondsSince(start)});
      window.clear();
      while (next_log <= trainer.episodes()) next_log += c.rl2.log_every;
    }
  }
  out.details = {{"extra_input", extra},
                 {"input_size", trainer.input_size()},
                 {"streams", c.rl2.streams},
                 {"rollout_steps", c.rl2.rollout_steps},
                 {"hidden_size", c.rl2.hidden_size},
                 {"final_entropy", entropy},
                 {"seconds_rollout", seconds_rollout},
                 {"seconds_update", seconds_update},
                 {"curve", "mean reward of the training trials ended since the previous point"}};
  return out;
}

}  // namespace

experiment::RunOutcomeLine RunCompareMethod(const PennaCompare& c, const std::string& method,
                                            uint64_t seed, const std::string& dir, int threads,
                                            bool quiet) {
  (void)quiet;
  experiment::RunOutcomeLine line;
  line.method = method;
  line.seed = seed;
  const auto start = std::chrono::steady_clock::now();
  if (method != "penna") fs::create_directories(dir);
  MethodResult r;
  if (method == "penna") {
    r = RunPenna(c, seed, dir, threads);
  } else if (method == "maml" || method == "cavia") {
    r = RunMeta(c, method, seed);
  } else {
    r = RunRl2(c, method, seed);
  }
  if (r.interrupted) {
    line.status = experiment::RunStatus::kInterrupted;
    line.message = "stopped before the end; nothing of this method's run is kept (rerun it)";
    return line;
  }
  const evolution::ScheduleOptions protocol = TrialProtocol(c, 1, r.num_goals);
  Rng rng(0);
  const evolution::Trial trial = evolution::DrawSchedule(protocol, rng)[0];
  const double optimal = evolution::OptimalTrialReward(trial, c.episodes, r.num_goals);
  Json summary = {{"experiment", c.experiment},
                  {"method", method},
                  {"seed", seed},
                  {"wall_seconds", SecondsSince(start)},
                  {"env_steps", r.env_steps},
                  {"episodes_per_trial", c.episodes},
                  {"optimal_trial_reward", optimal},
                  {"training_episodes", r.curve.empty() ? 0 : r.curve.back().episodes},
                  {"final_trial_reward", r.curve.empty() ? 0.0 : r.curve.back().trial_reward},
                  {"details", r.details}};
  if (evolution::WorldCommunicator().rank() == 0) {
    WriteFileAtomic(dir + "/curve.csv", CurveCsv(r.curve));
    WriteFileAtomic(dir + "/compare.json", summary.dump(2) + "\n");
  }
  return line;
}

}  // namespace neuromod::systems::penna
