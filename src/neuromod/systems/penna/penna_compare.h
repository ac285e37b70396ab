// The Fig. 3.4 / 3.5 comparison (thesis §3.5.1): PENN-A against MAML, CAVIA, RL² and RL² with the
// extra input, all on the fully aliased CT-graph of depth 2 with PENN-A's trial protocol (trials
// of `episodes` episodes, `tasks` goals, the switch drawn in 35..65 of 100; observations only as
// input except for rl2-extra). Experiment kind "penna-compare", built-in `penna-compare-ct-d2`.
//
// Methods and what each one's curve is (DIR/<method>/seed<k>/curve.csv: training episodes so far
// → mean trial reward, i.e. PENN-A's fitness, and that ÷ episodes per trial = the average reward
// per episode the thesis plots):
//  - penna: a PENN-A run (penna_run.h; section `penna`), the best individual's fitness per
//    generation, at (generation + 1) × population × trials × episodes episodes;
//  - maml, cavia: meta-training by systems/metarl (sections `maml`, `cavia`: metarl configs),
//    and every `eval_every` iterations `eval_trials` trials played with within-trial adaptation
//    (meta_trial_baseline.h); episodes = iterations × meta_batch × batch × 2 (pre + post);
//  - rl2, rl2-extra: RL² trained by recurrent PPO (rl2_baseline.h; section `rl2`), the mean
//    reward of the training trials that ended in each `log_every` episodes.
// The horizontal axis is thus each method's own training episodes, the thesis's scaling of
// "evaluations to the approximate number of episodes". The optimum is evolution/schedule.h's
// ideal searcher (96.5 per trial, 0.965 per episode).
#ifndef NEUROMOD_SYSTEMS_PENNA_PENNA_COMPARE_H_
#define NEUROMOD_SYSTEMS_PENNA_PENNA_COMPARE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/experiment/experiment.h"
#include "neuromod/rl/recurrent/recurrent_ppo.h"

namespace neuromod::systems::penna {

struct CompareRl2 {
  int64_t episodes = 400000;  // training budget per run
  int64_t streams = 16;
  int64_t rollout_steps = 128;
  int64_t hidden_size = 128;
  int64_t log_every = 4000;  // episodes per curve point
  rl::RecurrentPpoOptions ppo;
};

struct PennaCompare {
  std::string experiment = "penna-compare";
  std::string summary;
  std::vector<std::string> methods = {"penna", "maml", "cavia", "rl2", "rl2-extra"};
  Json env_config = "ctgraph/penna_d2.yaml";
  int episodes = 100;
  int tasks = 2;
  Json penna = Json::object();  // a penna experiment tree (penna_experiment.h)
  Json maml = Json::object();   // metarl config trees (metarl_config.h)
  Json cavia = Json::object();
  int64_t eval_every = 10;   // meta-iterations between trial evaluations
  int64_t eval_trials = 8;   // trials per evaluation
  int64_t adapt_every = 10;  // episodes per within-trial adaptation block
  CompareRl2 rl2;
  Json reference = nullptr;
};

const Schema<PennaCompare>& PennaCompareSchema();
PennaCompare ParsePennaCompare(const Json& config);
// Validates the whole tree (every section resolved through its own schema) and returns it with
// the environment config and each method's config in full.
Json ResolvePennaCompare(const Json& config, const std::string& config_root);

// One point of a method's curve.
struct CurvePoint {
  int64_t episodes = 0;       // training episodes so far
  double trial_reward = 0.0;  // mean summed reward per trial
  double seconds = 0.0;       // wall time so far
};
std::string CurveCsv(const std::vector<CurvePoint>& points);
std::vector<CurvePoint> ReadCurveCsv(const std::string& path);

// Runs one method × seed into `dir`; writes curve.csv and summary.json.
experiment::RunOutcomeLine RunCompareMethod(const PennaCompare& resolved, const std::string& method,
                                            uint64_t seed, const std::string& dir, int threads,
                                            bool quiet);

experiment::ReportResult ReportPennaCompare(const std::vector<std::string>& dirs,
                                            const experiment::ReportRequest& request);

}  // namespace neuromod::systems::penna

#endif  // NEUROMOD_SYSTEMS_PENNA_PENNA_COMPARE_H_
