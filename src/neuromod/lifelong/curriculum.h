// Lifelong-learning curricula and their protocol (thesis §5.5; reference: mask-lrl's
// `run_iterations_w_oracle`, dlpbc/mask-lrl 584f785 `deep_rl/utils/trainer_ll.py`;
// docs/reference/mask_lrl.md §6–7).
//
// A curriculum is a list of tasks — an environment, its config, task overrides (e.g. the CT-graph
// goal leaf) and a one-hot label — learned one after another for `steps_per_task` environment
// steps each, with an oracle giving task boundaries and labels. Every `eval_interval` training
// iterations every task of the curriculum (including tasks not seen yet) is evaluated with
// `eval_episodes` greedy episodes; the rows form the lifelong evaluation curve (eval.csv). The
// single-task expert (`ste`) trains a fresh agent on each task alone, for forward transfer.
#ifndef NEUROMOD_LIFELONG_CURRICULUM_H_
#define NEUROMOD_LIFELONG_CURRICULUM_H_

#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/experiment/experiment.h"

namespace neuromod::lifelong {

struct TaskSpec {
  std::string name;  // e.g. "d3:010"
  std::string env;   // registered environment name
  Json env_config;   // fully resolved environment config (file + overrides)
  int label = 0;     // one-hot label index
};

struct CurriculumOptions {
  std::string experiment = "curriculum";
  std::string kind = "curriculum";
  std::string summary;
  std::vector<std::string> methods = {"ppo"};
  int label_dim = 0;
  int64_t steps_per_task = 102400;
  int num_workers = 4;
  int eval_interval = 10;  // training iterations between evaluations
  int eval_episodes = 10;
  int eval_max_episode_steps = 1000;  // safety cap for environments without a time limit
  int checkpoint_interval = 0;        // iterations; 0 = checkpoint at task boundaries only
  std::string against = "";           // reference method of the significance tests
  // Fig. 5.8: record the action probabilities along the optimal trajectory of this task (index)
  // when its training starts; -1 = off. Needs an environment whose --info has optimal_actions.
  int analysis_task = -1;
  Json tasks = Json::array();              // as written; see ParseTasks
  Json agent = Json::object();             // config merged into every method's defaults
  Json method_overrides = Json::object();  // per-method config: {mask-blc: {...}}
  // The thesis's table for this experiment: {source, methods: {m: {total_eval: [mean, ci],
  // forward_transfer: [mean, ci]}}}, printed beside the measured figures by the report.
  Json reference = Json();
};

const Schema<CurriculumOptions>& CurriculumSchema();

// Parses the `tasks` list: each entry {name?, env, config?: file or mapping, set?: mapping,
// label}; `config` files are relative to `config_root`. Env configs are validated and resolved;
// task names must be unique (they are eval.csv's columns).
std::vector<TaskSpec> ParseTasks(const Json& tasks, const std::string& config_root, int label_dim);

// The method config a run uses: the method's defaults, then `agent`, then its override.
Json MethodConfig(const CurriculumOptions& options, const std::string& method);

// Validates a whole curriculum experiment tree — tasks, every method's config, steps_per_task a
// whole number of iterations of every method, analysis_task inside the curriculum — and returns
// it fully resolved (tasks' env configs and every method's config written out).
Json ResolveCurriculum(const Json& config);

// Runs every method × seed of the request into request.out_dir (see docs/cli.md for the layout),
// `request.threads` runs side by side, then attaches forward transfer to the summaries.
experiment::RunResults RunCurriculum(const Json& resolved, const experiment::RunRequest& request);

}  // namespace neuromod::lifelong

#endif  // NEUROMOD_LIFELONG_CURRICULUM_H_
