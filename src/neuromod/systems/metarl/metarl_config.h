// The configuration of a meta-RL experiment (thesis Ch. 4, Tables 4.1–4.2; the reference
// scripts' settings are in configs/experiments/metarl-*.yaml and docs/metarl.md), validated at
// the boundary by its Schema: every key with its default, an allowed range, and a help text.
#ifndef NEUROMOD_SYSTEMS_METARL_METARL_CONFIG_H_
#define NEUROMOD_SYSTEMS_METARL_METARL_CONFIG_H_

#include <cstdint>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/systems/metarl/cavia/meta_tester.h"
#include "neuromod/systems/metarl/cavia/meta_trainer.h"
#include "neuromod/systems/metarl/engine/mlp_layout.h"

namespace neuromod::metarl {

struct PolicyConfig {
  int64_t context_size = 5;  // CAVIA's num_context_params (0 for MAML)
  int64_t hidden_size = 100;
  int64_t num_layers = 2;
  int64_t nm_size = 4;  // modulators per layer of the NPN (and the size-matched controls)
  std::string gate = "hard";
  std::string hard_gradient = "zero";
};

struct TrpoConfig {
  double max_kl = 1e-2;
  int64_t cg_iterations = 10;
  double cg_damping = 1e-5;
  int64_t line_search_steps = 15;
  double backtrack_ratio = 0.8;
  std::string shs = "cg";  // rl::ShsProduct: cg | product
};

struct AnalysisConfig {
  int64_t tasks = 10;         // navigation tasks in the CKA analysis (CT-graph: every leaf)
  int64_t trajectories = 10;  // trajectories per task entering the CKA samples
};

struct MetaRlConfig {
  std::string env = "nav2d";
  Json env_config = Json::object();  // the environment's config tree
  std::string algorithm = "cavia";
  int64_t iterations = 501;  // num_batches
  int64_t meta_batch = 20;   // tasks per iteration
  int64_t batch = 20;        // trajectories per task (fast_batch_size)
  double fast_lr = 0.5;
  double gamma = 0.95;
  double tau = 1.0;
  int64_t test_every = 10;
  int64_t test_tasks = 20;  // the reference meta-tests meta_batch_size tasks
  int64_t test_batch = 40;
  int64_t test_updates = 4;
  bool halve_test_lr = false;
  std::string hvp = "exact";
  std::string mixed_term = "auto";
  std::string dedup = "auto";
  double finite_difference_eps = 1e-5;
  PolicyConfig policy;
  TrpoConfig trpo;
  AnalysisConfig analysis;
  int64_t checkpoint_interval = 10;
};

const Schema<MetaRlConfig>& MetaRlSchema();

// The NPN described by the config, for an environment with these spaces (the base of
// ResolvePolicy).
MlpSpec BaseSpec(const MetaRlConfig& config, const env::Space& observation_space,
                 const env::Space& action_space);
MetaTrainerOptions TrainerOptions(const MetaRlConfig& config);
MetaTestOptions TestOptions(const MetaRlConfig& config, bool keep_rollouts);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_METARL_CONFIG_H_
