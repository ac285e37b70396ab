#include "neuromod/systems/metarl/metarl_job.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/files.h"
#include "neuromod/core/rng.h"
#include "neuromod/core/timing.h"
#include "neuromod/evolution/communicator.h"
#include "neuromod/experiment/interrupt.h"
#include "neuromod/experiment/run_checkpoint.h"
#include "neuromod/experiment/run_directory.h"
#include "neuromod/experiment/run_summary.h"
#include "neuromod/systems/metarl/metarl_run.h"
#include "neuromod/systems/metarl/run_files.h"

namespace neuromod::metarl {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using experiment::RunStatus;

class MetaRlJob {
 public:
  explicit MetaRlJob(const MetaRlJobSpec& spec)
      : spec_(spec),
        config_(*spec.config),
        run_(config_, spec.policy, spec.seed, spec.threads),
        checkpoint_(spec.dir),
        policy_name_(PolicyKindName(spec.policy)),
        writer_(evolution::WorldCommunicator().rank() == 0) {}

  MetaRlJobOutcome Execute() {
    if (writer_) fs::create_directories(spec_.dir);
    if (spec_.eval_only) return EvaluateOnly();
    const std::string summary_path = spec_.dir + "/summary.json";
    if (spec_.resume && FileExists(summary_path)) {
      MetaRlJobOutcome done;
      done.status = RunStatus::kCompleted;
      done.summary = ReadSummary(summary_path);
      Count(config_.iterations);
      return done;
    }
    if (writer_ && spec_.resume) experiment::RemoveStaleTemporaries(spec_.dir);
    if (writer_) WriteFileAtomic(spec_.dir + "/config.yaml", ToYaml(RunConfig()));
    start_ = Clock::now();
    if (spec_.resume) LoadCheckpoint();
    Count(run_.state().next_iteration);

    MetaRlCallbacks callbacks;
    callbacks.iteration = [&](const IterationStats& stats, double seconds) {
      train_rows_ += TrainCsvRow(stats, seconds);
      env_steps_ += stats.env_steps;
      seconds_sampling_ += stats.sampling_seconds;
      seconds_update_ += seconds - stats.sampling_seconds;
      Count(1);
    };
    callbacks.meta_test = [&](int64_t iteration, const MetaTestResult& r, double seconds) {
      meta_test_rows_ += MetaTestCsvRows(iteration, "training", r);
      test_env_steps_ += r.env_steps;
      seconds_meta_test_ += seconds;
    };
    while (run_.state().next_iteration < config_.iterations) {
      const int64_t next = run_.state().next_iteration + 1;
      try {
        run_.Train(next, callbacks);
      } catch (const RuntimeFailure& e) {
        FlushLogs();
        MetaRlJobOutcome failed;
        failed.message = std::string(e.what()) + "; " + CheckpointNote();
        return failed;
      }
      if (spec_.stop_after_iterations > 0 && next >= spec_.stop_after_iterations) {
        MetaRlJobOutcome killed;
        killed.status = RunStatus::kInterrupted;
        killed.message = "stopped after " + std::to_string(next) + " iterations (testing hook)";
        return killed;
      }
      const bool stop = experiment::StopRequested();
      if (next % config_.checkpoint_interval == 0 || next == config_.iterations || stop) {
        SaveCheckpoint();
      }
      if (stop && next < config_.iterations) {
        MetaRlJobOutcome interrupted;
        interrupted.status = RunStatus::kInterrupted;
        interrupted.message = "stopped after iteration " + std::to_string(next) +
                              "; checkpoint in " + checkpoint_.path();
        return interrupted;
      }
    }
    MetaRlJobOutcome outcome;
    outcome.summary = Finish();
    outcome.status = RunStatus::kCompleted;
    return outcome;
  }

 private:
  void Count(int64_t iterations) {
    if (spec_.iterations_done) spec_.iterations_done->fetch_add(iterations);
  }

  Json RunConfig() const {
    return {{"experiment", spec_.experiment},
            {"policy", policy_name_},
            {"seed", spec_.seed},
            {"num_parameters", run_.num_parameters()},
            {"config", MetaRlSchema().ToJson(config_)}};
  }

  std::string CheckpointNote() const {
    if (last_checkpoint_ < 0) {
      return "no checkpoint was written before it (they are written every checkpoint_interval = " +
             std::to_string(config_.checkpoint_interval) + " iterations)";
    }
    return "the last good checkpoint (after iteration " + std::to_string(last_checkpoint_) +
           ") is kept in " + checkpoint_.path();
  }

  void FlushLogs() {
    if (!writer_) return;
    WriteFileAtomic(spec_.dir + "/train.csv", TrainCsvHeader() + train_rows_);
    WriteFileAtomic(spec_.dir + "/meta_test.csv", MetaTestCsvHeader() + meta_test_rows_);
  }

  void SaveCheckpoint() {
    if (!writer_) return;  // under mpirun only rank 0 writes; every rank holds the same state
    const MetaRlState& s = run_.state();
    const Json state = {
        {"policy", policy_name_},
        {"seed", spec_.seed},
        {"algorithm", config_.algorithm},
        {"num_parameters", run_.num_parameters()},
        {"next_iteration", s.next_iteration},
        {"best_iteration", s.best_iteration},
        {"best_return", s.best_iteration >= 0 ? Json(s.best_return) : Json(nullptr)},
        {"env_steps", env_steps_},
        {"test_env_steps", test_env_steps_},
        {"wall_seconds", previous_wall_ + SecondsSince(start_)},
        {"seconds", {seconds_sampling_, seconds_update_, seconds_meta_test_}}};
    checkpoint_.Save(state, [&](const std::string& staging) {
      WriteParameters(staging + "/theta.bin", s.theta);
      if (!s.best_theta.empty()) WriteParameters(staging + "/best_theta.bin", s.best_theta);
      WriteFileAtomic(staging + "/train.csv", train_rows_);
      WriteFileAtomic(staging + "/meta_test.csv", meta_test_rows_);
    });
    last_checkpoint_ = s.next_iteration;
    FlushLogs();
  }

  // Restores the run from its checkpoint, every field checked against this run; a missing
  // checkpoint starts afresh.
  bool LoadCheckpoint() {
    const auto snapshot = checkpoint_.Load();
    if (!snapshot) return false;
    const Json& state = snapshot->state;
    const experiment::StateReader r(state, snapshot->dir + "/state.json");
    if (r.At("policy") != policy_name_) {
      r.Fail("policy", "is " + r.At("policy").dump() + "; this run is '" + policy_name_ + "'");
    }
    if (r.At("algorithm") != config_.algorithm) {
      r.Fail("algorithm",
             "is " + r.At("algorithm").dump() + "; this run uses '" + config_.algorithm + "'");
    }
    const int64_t p = run_.num_parameters();
    r.Int("num_parameters", p, p);
    const auto seed = static_cast<int64_t>(spec_.seed);
    if (r.At("seed") != spec_.seed)
      r.Fail("seed", "differs from this run's seed " + std::to_string(seed));
    MetaRlState s;
    s.next_iteration = r.Int("next_iteration", 0, config_.iterations);
    s.best_iteration = r.Int("best_iteration", -1, s.next_iteration - 1);
    s.theta = ReadParameters(snapshot->dir + "/theta.bin", p);
    if (s.best_iteration >= 0) {
      s.best_return = r.Number("best_return", -1e300, 1e300);
      s.best_theta = ReadParameters(snapshot->dir + "/best_theta.bin", p);
    }
    env_steps_ = r.Int("env_steps", 0, std::numeric_limits<int64_t>::max());
    test_env_steps_ = r.Int("test_env_steps", 0, std::numeric_limits<int64_t>::max());
    previous_wall_ = r.Number("wall_seconds", 0.0, 1e12);
    const auto seconds = r.Numbers("seconds", 3);
    for (double v : seconds) {
      if (v < 0) r.Fail("seconds", "holds a negative time");
    }
    seconds_sampling_ = seconds[0];
    seconds_update_ = seconds[1];
    seconds_meta_test_ = seconds[2];
    train_rows_ = ReadFile(snapshot->dir + "/train.csv");
    meta_test_rows_ = ReadFile(snapshot->dir + "/meta_test.csv");
    run_.Restore(s);
    last_checkpoint_ = s.next_iteration;
    return true;
  }

  MetaTestResult FinalTest(std::span<const float> theta) {
    const auto t0 = Clock::now();
    MetaTestResult r = run_.MetaTest(theta, FinalTestSeed(spec_.seed));
    test_env_steps_ += r.env_steps;
    seconds_meta_test_ += SecondsSince(t0);
    return r;
  }

  Json Finish() {
    const MetaRlState& s = run_.state();
    const MetaTestResult final_test = FinalTest(s.theta);
    meta_test_rows_ += MetaTestCsvRows(config_.iterations, "final", final_test);
    Json best = nullptr;
    if (!s.best_theta.empty()) {
      const MetaTestResult best_test = FinalTest(s.best_theta);
      meta_test_rows_ += MetaTestCsvRows(s.best_iteration, "best", best_test);
      best = MetaTestJson(best_test);
    }
    const auto t0 = Clock::now();
    const RepresentationSimilarity analysis =
        run_.Analyse(s.theta, DeriveSeed(spec_.seed, kAnalysisStream));
    seconds_meta_test_ += SecondsSince(t0);
    Json analysis_json = analysis.ToJson();
    analysis_json["policy"] = policy_name_;
    analysis_json["seed"] = spec_.seed;
    analysis_json["iteration"] = config_.iterations;
    if (writer_) WriteFileAtomic(spec_.dir + "/analysis.json", analysis_json.dump() + "\n");
    FlushLogs();

    experiment::RunSummary base;
    base.experiment = spec_.experiment;
    base.method = policy_name_;
    base.seed = spec_.seed;
    base.wall_seconds = previous_wall_ + SecondsSince(start_);
    base.env_steps = env_steps_;
    base.reports_forward_transfer = false;
    base.timing.seconds_inference = seconds_sampling_;
    base.timing.seconds_update = seconds_update_;
    base.timing.seconds_evaluation = seconds_meta_test_;
    base.timing.env_steps_per_second =
        base.wall_seconds > 0 ? static_cast<double>(env_steps_) / base.wall_seconds : 0.0;
    Json summary = Json::object();
    base.WriteTo(summary);
    summary["policy"] = policy_name_;
    summary["algorithm"] = config_.algorithm;
    summary["iterations"] = config_.iterations;
    summary["num_parameters"] = run_.num_parameters();
    summary["meta_test"] = MetaTestJson(final_test);
    // The final meta-test per task (e.g. the two Half-Cheetah directions separately).
    Json per_task = Json::array();
    for (size_t i = 0; i < final_test.tasks.size(); ++i) {
      Json returns = Json::array();
      for (const auto& update : final_test.task_returns) returns.push_back(update[i]);
      per_task.push_back(
          {{"task", run_.task_family().ToJson(final_test.tasks[i])}, {"mean_return", returns}});
    }
    summary["meta_test_tasks"] = per_task;
    summary["meta_test_best"] = best;
    summary["best_iteration"] = s.best_iteration;
    summary["best_return"] = s.best_iteration >= 0 ? Json(s.best_return) : Json(nullptr);
    summary["meta_test_env_steps"] = test_env_steps_;
    if (writer_) WriteFileAtomic(spec_.dir + "/summary.json", summary.dump(2) + "\n");
    return summary;
  }

  MetaRlJobOutcome EvaluateOnly() {
    MetaRlJobOutcome outcome;
    if (!LoadCheckpoint()) {
      outcome.message = "--eval-only: no checkpoint in " + checkpoint_.path();
      return outcome;
    }
    const MetaTestResult r = FinalTest(run_.state().theta);
    const Json out = {{"policy", policy_name_},
                      {"seed", spec_.seed},
                      {"iteration", run_.state().next_iteration},
                      {"meta_test", MetaTestJson(r)}};
    if (writer_) WriteFileAtomic(spec_.dir + "/eval_only.json", out.dump(2) + "\n");
    outcome.status = RunStatus::kCompleted;
    outcome.summary = out;
    return outcome;
  }

  static Json ReadSummary(const std::string& path) {
    Json summary;
    try {
      summary = Json::parse(ReadFile(path));
    } catch (const Json::exception& e) {
      throw RuntimeFailure(path + " is not valid JSON: " + e.what());
    }
    experiment::RunSummary::ReadFrom(summary, path);  // the common keys, checked
    if (!summary.contains("meta_test") || !summary["meta_test"].is_array()) {
      throw RuntimeFailure(path + ": missing the meta_test list");
    }
    return summary;
  }

  const MetaRlJobSpec& spec_;
  const MetaRlConfig& config_;
  MetaRlRun run_;
  experiment::RunCheckpoint checkpoint_;
  std::string policy_name_;
  bool writer_;  // rank 0 (or the only process) writes the run's files
  std::string train_rows_, meta_test_rows_;
  int64_t env_steps_ = 0, test_env_steps_ = 0;
  int64_t last_checkpoint_ = -1;
  double seconds_sampling_ = 0.0, seconds_update_ = 0.0, seconds_meta_test_ = 0.0;
  double previous_wall_ = 0.0;
  Clock::time_point start_ = Clock::now();
};

}  // namespace

uint64_t FinalTestSeed(uint64_t run_seed) { return DeriveSeed(run_seed, kFinalTestStream); }

MetaRlJobOutcome RunMetaRlJob(const MetaRlJobSpec& spec) {
  NEUROMOD_CHECK(spec.config != nullptr, "meta-RL job without a config");
  MetaRlJob job(spec);
  return job.Execute();
}

}  // namespace neuromod::metarl
