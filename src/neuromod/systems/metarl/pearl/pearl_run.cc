#include "neuromod/systems/metarl/pearl/pearl_run.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/files.h"
#include "neuromod/core/timing.h"
#include "neuromod/experiment/interrupt.h"
#include "neuromod/experiment/run_checkpoint.h"
#include "neuromod/experiment/run_directory.h"
#include "neuromod/experiment/run_summary.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/systems/metarl/pearl/pearl_algorithm.h"

namespace neuromod::metarl {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using experiment::RunStatus;
using internal::Concat;

std::string Number10(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

bool Finite(const PearlLosses& l) {
  for (double v : {l.qf_loss, l.vf_loss, l.policy_loss, l.kl_div, l.z_mean_abs, l.z_variance}) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// CSV rows, kept in the checkpoint so that a resumed run rewrites the same files.
struct TrainRow {
  int64_t iteration = 0, env_steps = 0, train_steps = 0;
  PearlLosses losses;
  Json ToJson() const {
    return {iteration,          env_steps,     train_steps,       losses.qf_loss,   losses.vf_loss,
            losses.policy_loss, losses.kl_div, losses.z_mean_abs, losses.z_variance};
  }
  static TrainRow FromJson(const Json& j) {
    TrainRow r;
    r.iteration = j.at(0).get<int64_t>();
    r.env_steps = j.at(1).get<int64_t>();
    r.train_steps = j.at(2).get<int64_t>();
    r.losses = {j.at(3).get<double>(), j.at(4).get<double>(), j.at(5).get<double>(),
                j.at(6).get<double>(), j.at(7).get<double>(), j.at(8).get<double>()};
    return r;
  }
};
struct EvalRow {
  int64_t iteration = 0, env_steps = 0;
  double test_return = 0.0;
  Json ToJson() const { return {iteration, env_steps, test_return}; }
  static EvalRow FromJson(const Json& j) {
    return {j.at(0).get<int64_t>(), j.at(1).get<int64_t>(), j.at(2).get<double>()};
  }
};
struct TimingRow {
  int64_t iteration = 0;
  double sample = 0.0, train = 0.0, eval = 0.0, cpu_sample = 0.0, cpu_train = 0.0;
  Json ToJson() const { return {iteration, sample, train, eval, cpu_sample, cpu_train}; }
  static TimingRow FromJson(const Json& j) {
    return {j.at(0).get<int64_t>(), j.at(1).get<double>(), j.at(2).get<double>(),
            j.at(3).get<double>(),  j.at(4).get<double>(), j.at(5).get<double>()};
  }
};

template <class Row>
Json RowsJson(const std::vector<Row>& rows) {
  Json out = Json::array();
  for (const auto& r : rows) out.push_back(r.ToJson());
  return out;
}

class PearlRun {
 public:
  explicit PearlRun(const PearlRunSpec& spec)
      : spec_(spec),
        x_(*spec.experiment),
        options_(PearlRunOptions(x_, spec.policy)),
        checkpoint_(spec.dir) {}

  PearlRunOutcome Execute() {
    fs::create_directories(spec_.dir);
    if (spec_.resume && FileExists(spec_.dir + "/summary.json")) {
      return {RunStatus::kCompleted, ""};
    }
    if (spec_.resume) experiment::RemoveStaleTemporaries(spec_.dir);
    Json config = PearlSchema().ToJson(options_);
    config["experiment"] = x_.experiment;
    config["seed"] = spec_.seed;
    config["eval_every"] = x_.eval_every;
    config["checkpoint_every"] = x_.checkpoint_every;
    config["meta_test_trajectories"] = x_.meta_test_trajectories;
    WriteFileAtomic(spec_.dir + "/config.yaml", ToYaml(config));
    start_ = Clock::now();
    algorithm_ = std::make_unique<PearlAlgorithm>(options_, spec_.seed);
    algorithm_->learner().set_threads(spec_.threads);
    if (spec_.resume) LoadCheckpoint();

    int64_t in_this_process = 0;
    while (algorithm_->iteration() < x_.iterations) {
      PearlIterationStats stats;
      try {
        stats = algorithm_->RunIteration();
      } catch (const RuntimeFailure& e) {
        return Fail(e.what(), algorithm_->iteration() + 1);
      }
      const int64_t done = algorithm_->iteration();
      if (spec_.poison_after_iterations > 0 && done == spec_.poison_after_iterations) {
        torch::NoGradGuard no_grad;
        algorithm_->learner().policy()->parameters().front().view({-1})[0] = NAN;
      }
      if (!Finite(stats.last_losses) || !algorithm_->learner().ParametersFinite()) {
        return Fail("a loss, posterior statistic or network parameter is NaN/Inf", done);
      }
      train_rows_.push_back(
          {stats.iteration, algorithm_->total_env_steps(), stats.train_steps, stats.last_losses});
      double seconds_eval = 0.0;
      if (done % x_.eval_every == 0 || done == x_.iterations) {
        const auto t0 = Clock::now();
        const double r = algorithm_->EvaluateTasks(algorithm_->eval_tasks());
        seconds_eval = SecondsSince(t0);
        if (!std::isfinite(r)) return Fail("the test-task return is NaN/Inf", done);
        eval_rows_.push_back({stats.iteration, algorithm_->total_env_steps(), r});
      }
      timing_rows_.push_back({stats.iteration, stats.seconds_sample, stats.seconds_train,
                              seconds_eval, stats.cpu_seconds_sample, stats.cpu_seconds_train});
      if (spec_.iterations_done) spec_.iterations_done->fetch_add(1);
      const bool last = done == x_.iterations;
      bool saved = false;
      if (done % x_.checkpoint_every == 0 || last) {
        SaveCheckpoint();
        saved = true;
      }
      ++in_this_process;
      if (!last && spec_.stop_after_iterations > 0 &&
          in_this_process >= spec_.stop_after_iterations) {
        return {RunStatus::kFailed, Concat("stopped after ", done, " iterations (test hook)")};
      }
      if (!last && experiment::StopRequested()) {
        if (!saved) SaveCheckpoint();
        return {RunStatus::kInterrupted,
                Concat("stopped after iteration ", done, "; checkpoint in ", checkpoint_.path())};
      }
    }
    FlushLogs();
    return Finish();
  }

 private:
  PearlRunOutcome Fail(const std::string& what, int64_t iteration) {
    FlushLogs();
    const std::string kept = last_checkpoint_ < 0
                                 ? std::string("no checkpoint had been written yet")
                                 : Concat("the last good checkpoint (after iteration ",
                                          last_checkpoint_, ") is kept in ", checkpoint_.path());
    return {RunStatus::kFailed, Concat(what, " (in iteration ", iteration, "); ", kept)};
  }

  void FlushLogs() const {
    std::ostringstream train, eval, timing;
    train << "iteration,env_steps,train_steps,qf_loss,vf_loss,policy_loss,kl_div,z_mean_abs,"
             "z_variance\n";
    for (const auto& r : train_rows_) {
      train << r.iteration << ',' << r.env_steps << ',' << r.train_steps << ','
            << Number10(r.losses.qf_loss) << ',' << Number10(r.losses.vf_loss) << ','
            << Number10(r.losses.policy_loss) << ',' << Number10(r.losses.kl_div) << ','
            << Number10(r.losses.z_mean_abs) << ',' << Number10(r.losses.z_variance) << '\n';
    }
    eval << "iteration,env_steps,test_return\n";
    for (const auto& r : eval_rows_) {
      eval << r.iteration << ',' << r.env_steps << ',' << Number10(r.test_return) << '\n';
    }
    timing << "iteration,seconds_sample,seconds_train,seconds_eval,cpu_seconds_sample,"
              "cpu_seconds_train\n";
    for (const auto& r : timing_rows_) {
      timing << r.iteration << ',' << Number10(r.sample) << ',' << Number10(r.train) << ','
             << Number10(r.eval) << ',' << Number10(r.cpu_sample) << ',' << Number10(r.cpu_train)
             << '\n';
    }
    WriteFileAtomic(spec_.dir + "/train.csv", train.str());
    WriteFileAtomic(spec_.dir + "/eval.csv", eval.str());
    WriteFileAtomic(spec_.dir + "/timing.csv", timing.str());
  }

  void SaveCheckpoint() {
    Json state = algorithm_->CounterState();
    state["policy"] = spec_.policy;
    state["seed"] = spec_.seed;
    state["wall_seconds"] = previous_wall_ + SecondsSince(start_);
    state["train_rows"] = RowsJson(train_rows_);
    state["eval_rows"] = RowsJson(eval_rows_);
    state["timing_rows"] = RowsJson(timing_rows_);
    checkpoint_.Save(state, [&](const std::string& staging) {
      algorithm_->learner().Save(staging + "/learner.pt");
      algorithm_->SaveBuffers(staging + "/buffers.bin");
    });
    last_checkpoint_ = algorithm_->iteration();
    FlushLogs();
  }

  void LoadCheckpoint() {
    const auto snapshot = checkpoint_.Load();
    if (!snapshot) return;  // nothing saved yet: start afresh
    const Json& state = snapshot->state;
    const experiment::StateReader r(state, snapshot->dir + "/state.json");
    if (r.At("policy") != spec_.policy) {
      r.Fail("policy", Concat("is ", r.At("policy").dump(), "; this run is '", spec_.policy, "'"));
    }
    const int64_t iteration = r.Int("iteration", 1, x_.iterations);
    const int64_t env_steps = r.Int("total_env_steps", 0, int64_t{1} << 50);
    const int64_t env_counter = r.Int("env_counter", 0, int64_t{1} << 50);
    const Json& words = r.Array("rng");
    std::array<uint64_t, 4> rng{};
    if (words.size() != 4) r.Fail("rng", "must hold the generator's 4 state words");
    for (size_t i = 0; i < 4; ++i) {
      if (!words[i].is_number_unsigned()) r.Fail("rng", "holds a value that is not a state word");
      rng[i] = words[i].get<uint64_t>();
    }
    previous_wall_ = r.Number("wall_seconds", 0.0, 1e12);
    try {
      for (const auto& j : r.Array("train_rows")) train_rows_.push_back(TrainRow::FromJson(j));
      for (const auto& j : r.Array("eval_rows")) eval_rows_.push_back(EvalRow::FromJson(j));
      for (const auto& j : r.Array("timing_rows")) timing_rows_.push_back(TimingRow::FromJson(j));
    } catch (const Json::exception& e) {
      r.Fail("train_rows/eval_rows/timing_rows", std::string("holds a malformed row: ") + e.what());
    }
    if (static_cast<int64_t>(train_rows_.size()) != iteration) {
      r.Fail("train_rows",
             Concat("has ", train_rows_.size(), " rows for ", iteration, " iterations"));
    }
    algorithm_->learner().Load(snapshot->dir + "/learner.pt");
    algorithm_->LoadBuffers(snapshot->dir + "/buffers.bin");
    algorithm_->RestoreCounters(iteration, env_steps, static_cast<uint64_t>(env_counter), rng);
    last_checkpoint_ = iteration;
  }

  // One row per test task: its parameters, the oracle's return (where known), and the mean and
  // variance of q(z|c) inferred from all of its meta-test context.
  static std::string PosteriorCsv(const PearlMetaTestResult& meta) {
    std::ostringstream csv;
    csv << "task";
    for (const auto& name : meta.task_parameter_names) csv << ',' << name;
    const bool oracle = !meta.oracle_return.empty();
    if (oracle) csv << ",oracle_return";
    const size_t latent = meta.posterior_mean.empty() ? 0 : meta.posterior_mean[0].size();
    for (size_t d = 0; d < latent; ++d) csv << ",mu_" << d;
    for (size_t d = 0; d < latent; ++d) csv << ",var_" << d;
    csv << '\n';
    for (size_t k = 0; k < meta.tasks.size(); ++k) {
      csv << meta.tasks[k];
      for (double v : meta.task_parameters[k]) csv << ',' << Number10(v);
      if (oracle) csv << ',' << Number10(meta.oracle_return[k]);
      for (double v : meta.posterior_mean[k]) csv << ',' << Number10(v);
      for (double v : meta.posterior_variance[k]) csv << ',' << Number10(v);
      csv << '\n';
    }
    return csv.str();
  }

  PearlRunOutcome Finish() {
    const auto t0 = Clock::now();
    const PearlMetaTestResult meta =
        algorithm_->MetaTest(algorithm_->eval_tasks(), x_.meta_test_trajectories);
    const double seconds_meta_test = SecondsSince(t0);
    std::ostringstream csv;
    csv << "task,trajectory,return\n";
    for (size_t k = 0; k < meta.tasks.size(); ++k) {
      for (size_t n = 0; n < meta.returns[k].size(); ++n) {
        if (!std::isfinite(meta.returns[k][n])) {
          return Fail("a meta-test return is NaN/Inf", algorithm_->iteration());
        }
        csv << meta.tasks[k] << ',' << n << ',' << Number10(meta.returns[k][n]) << '\n';
      }
    }
    WriteFileAtomic(spec_.dir + "/meta_test.csv", csv.str());
    WriteFileAtomic(spec_.dir + "/posterior.csv", PosteriorCsv(meta));

    experiment::RunSummary s;
    s.experiment = x_.experiment;
    s.method = spec_.policy;
    s.seed = spec_.seed;
    s.wall_seconds = previous_wall_ + SecondsSince(start_);
    s.env_steps = algorithm_->total_env_steps();
    s.reports_forward_transfer = false;
    for (const auto& r : timing_rows_) {
      s.timing.seconds_env += r.sample;  // collection: environment steps and acting
      s.timing.seconds_update += r.train;
      s.timing.seconds_evaluation += r.eval;
    }
    s.timing.seconds_evaluation += seconds_meta_test;
    s.timing.env_steps_per_second =
        s.timing.seconds_env > 0 ? static_cast<double>(s.env_steps) / s.timing.seconds_env : 0.0;
    Json out = Json::object();
    s.WriteTo(out);
    out["iterations"] = algorithm_->iteration();
    out["final_test_return"] = eval_rows_.back().test_return;
    Json curve = Json::array();
    for (size_t n = 0; n < meta.mean_per_trajectory.size(); ++n) {
      curve.push_back({{"trajectory", n}, {"mean_return", meta.mean_per_trajectory[n]}});
    }
    out["meta_test"] = curve;
    WriteFileAtomic(spec_.dir + "/summary.json", out.dump(2) + "\n");
    return {RunStatus::kCompleted, ""};
  }

  const PearlRunSpec& spec_;
  const PearlExperimentOptions& x_;
  PearlOptions options_;
  experiment::RunCheckpoint checkpoint_;
  std::unique_ptr<PearlAlgorithm> algorithm_;
  std::vector<TrainRow> train_rows_;
  std::vector<EvalRow> eval_rows_;
  std::vector<TimingRow> timing_rows_;
  Clock::time_point start_;
  double previous_wall_ = 0.0;
  int64_t last_checkpoint_ = -1;
};

}  // namespace

PearlRunOutcome ExecutePearlRun(const PearlRunSpec& spec) { return PearlRun(spec).Execute(); }

}  // namespace neuromod::metarl
