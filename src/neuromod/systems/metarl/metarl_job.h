// One run of a meta-RL experiment — one policy, one seed — into DIR/<policy>/seed<k>/ (docs/cli.md
// run directory): config.yaml, train.csv (per iteration), meta_test.csv (every test_every
// iterations during training, then the final and best policies), summary.json (RunSummary plus
// the final meta-test as the contract's `meta_test` list and the parameter count), analysis.json
// (tasks × tasks CKA of the final policy, thesis §4.6.2) and checkpoint/ (RunCheckpoint: state.json
// with θ, the best θ and the CSV rows so far as payloads).
//
// Checkpoints are written every `checkpoint_interval` iterations, after the last one and when a
// stop is requested; iteration k's randomness derives from (seed, k) (metarl_run.h), so a run
// resumed from any checkpoint ends bit-identical (θ, meta_test.csv, summary figures) to an
// uninterrupted one. Non-finite parameters stop the run with the last good checkpoint named.
#ifndef NEUROMOD_SYSTEMS_METARL_METARL_JOB_H_
#define NEUROMOD_SYSTEMS_METARL_METARL_JOB_H_

#include <atomic>
#include <cstdint>
#include <string>

#include "neuromod/core/config.h"
#include "neuromod/experiment/experiment.h"
#include "neuromod/systems/metarl/metarl_config.h"

namespace neuromod::metarl {

struct MetaRlJobSpec {
  std::string experiment;
  const MetaRlConfig* config = nullptr;
  PolicyKind policy = PolicyKind::kNpn;
  uint64_t seed = 0;
  std::string dir;  // DIR/<policy>/seed<k>
  bool resume = false;
  int threads = 1;         // compute threads of the meta-update (results do not depend on it)
  bool eval_only = false;  // re-run the final meta-test of the checkpoint into eval_only.json
  std::atomic<int64_t>* iterations_done = nullptr;  // progress counter shared by parallel runs
  // Testing hook: stop as if killed (no checkpoint) after this many iterations; 0 = never.
  int64_t stop_after_iterations = 0;
};

struct MetaRlJobOutcome {
  experiment::RunStatus status = experiment::RunStatus::kFailed;
  std::string message;  // what failed (or why it stopped) and what was kept
  Json summary;
};

MetaRlJobOutcome RunMetaRlJob(const MetaRlJobSpec& spec);

// Generator seed of the meta-tests after training (final and best policy: the same tasks).
uint64_t FinalTestSeed(uint64_t run_seed);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_METARL_JOB_H_
