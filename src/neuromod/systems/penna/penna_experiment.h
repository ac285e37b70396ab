// The "penna" experiment kind's configuration (thesis Ch. 3, §3.5–3.6): what a YAML file under
// configs/experiments/penna-*.yaml may say, validated through one Schema, and its translation to
// the PENN-A run options (penna.h). The defaults are the reference's CT-graph depth-2 settings
// (dlpbc/penn-a 1f11e03, README command `-g 200 -p 600 -e 100`, `train_ctgraph.py`); the
// depth-3 and T-maze experiments override what differs.
//
// Run seed k (`--seed k`, `--seeds N`) evolves with seed `seed + k`, so seed 0 is the
// reference's default seed (1001 for the CT-graph, 1805 for the T-maze).
#ifndef NEUROMOD_SYSTEMS_PENNA_PENNA_EXPERIMENT_H_
#define NEUROMOD_SYSTEMS_PENNA_PENNA_EXPERIMENT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/systems/penna/penna.h"

namespace neuromod::systems::penna {

struct PennaExperiment {
  std::string experiment = "penna";
  std::string summary;
  std::vector<std::string> methods = {"penna"};
  std::string env = "ctgraph";
  // A file under configs/envs/ (e.g. ctgraph/penna_d2.yaml) or the config itself; resolving
  // replaces it with the environment's full config.
  Json env_config = "ctgraph/penna_d2.yaml";
  uint64_t seed = 1001;
  int generations = 200;
  int population = 600;
  // Trial schedule.
  int trials = 4;
  int episodes = 100;
  int tasks = 2;
  std::string switch_rule = "ctgraph";  // ctgraph (35..65 of 100) | segments (T-maze)
  // Network.
  int standard_neurons = 3;
  int modulatory_neurons = 3;
  int passes = 5;
  double noise = 0.001;
  // "float" (fast, float32) or "reference" (the authors' float64 activations; network.h).
  std::string precision = "float";
  bool plasticity = true;
  // Genetic algorithm.
  evolution::GaOptions ga;  // population and neuron counts come from the keys above
  // Feature extractor.
  AutoencoderOptions autoencoder;
  int buffer_factor = 10;
  bool train_extractor = true;
  // Run bookkeeping.
  int checkpoint_interval = 1;     // generations between checkpoints (the last one always)
  int stop_after_generations = 0;  // end this invocation after N generations as if stopped
  double target_fraction = 0.9;    // the target: best ≥ fraction × optimal fitness
  Json reference = nullptr;        // the thesis's figures, printed by the report
};

const Schema<PennaExperiment>& PennaExperimentSchema();

// The schema check of an option that must be > 0 (learning rates, ε, clips), shared by the
// penna and penna-compare schemas.
Check<double> Positive();

// Parses a (resolved or user) tree; "kind" and "_config_root" are ignored.
PennaExperiment ParsePennaExperiment(const Json& config);

// Validates the whole tree (the environment's config included, loaded from
// `<config_root>/envs/<file>` when it is a file name) and returns it fully resolved.
Json ResolvePennaExperiment(const Json& config, const std::string& config_root);

// The run options of run seed `run_seed` (the resolved config's env_config is a mapping).
PennaOptions ToPennaOptions(const PennaExperiment& experiment, uint64_t run_seed, int threads);

}  // namespace neuromod::systems::penna

#endif  // NEUROMOD_SYSTEMS_PENNA_PENNA_EXPERIMENT_H_
