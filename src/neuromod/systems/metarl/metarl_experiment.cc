// The "metarl" experiment kind (thesis Ch. 4): resolves and validates a meta-RL experiment
// (experiment keys beside the MetaRlConfig tree, the environment config loaded from its file and
// written out in full), runs every policy × seed (`threads` runs side by side on the core thread
// pool, each on one compute thread, so a run's numbers do not depend on the thread count),
// prints each policy's parameter count, and reports through metarl_report.h. Also registers the
// built-in experiments (configs/experiments/metarl-*.yaml).
#include <algorithm>
#include <atomic>
#include <filesystem>
#include <iostream>
#include <set>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/evolution/communicator.h"
#include "neuromod/experiment/experiment.h"
#include "neuromod/experiment/run_jobs.h"
#include "neuromod/systems/metarl/metarl_job.h"
#include "neuromod/systems/metarl/metarl_report.h"
#include "neuromod/systems/metarl/metarl_run.h"
#include "neuromod/systems/metarl/tasks.h"

namespace neuromod::metarl {
namespace {

// Keys of an experiment file that are not part of the MetaRlConfig tree.
const std::vector<std::string> kExperimentKeys = {
    "experiment", "kind", "summary", "methods", "against", "reference", "_config_root"};

std::vector<std::string> DefaultPolicies() { return {"spn", "npn"}; }

// Splits the experiment keys off `tree` (which keeps the MetaRlConfig keys).
Json TakeExperimentKeys(Json& tree) {
  Json head = Json::object();
  for (const auto& k : kExperimentKeys) {
    if (tree.contains(k)) {
      head[k] = tree[k];
      tree.erase(k);
    }
  }
  return head;
}

std::string StringKey(const Json& head, const std::string& key, const std::string& fallback) {
  if (!head.contains(key)) return fallback;
  if (!head[key].is_string()) {
    throw ConfigError("config key '" + key + "': value " + head[key].dump() +
                      " is not allowed; expected a string");
  }
  return head[key].get<std::string>();
}

PolicyKind PolicyFromConfig(const std::string& name, const std::string& key) {
  try {
    return ParsePolicyKind(name);
  } catch (const UsageError& e) {
    throw ConfigError("config key '" + key + "': " + e.what());
  }
}

std::vector<std::string> ParsePolicies(const Json& head) {
  if (!head.contains("methods")) return DefaultPolicies();
  const Json& list = head["methods"];
  if (!list.is_array() || list.empty()) {
    throw ConfigError("config key 'methods': value " + list.dump() +
                      " is not allowed; expected a non-empty list of policies (spn, npn, "
                      "spn-wide, spn-deep)");
  }
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const auto& m : list) {
    if (!m.is_string()) {
      throw ConfigError("config key 'methods': entry " + m.dump() + " is not a policy name");
    }
    const std::string name = m.get<std::string>();
    PolicyFromConfig(name, "methods");
    if (!seen.insert(name).second) {
      throw ConfigError("config key 'methods': policy '" + name + "' is listed twice");
    }
    out.push_back(name);
  }
  return out;
}

MlpSpec PolicySpec(const MetaRlConfig& config, PolicyKind kind) {
  const auto probe = MakeEnvironmentFactory(config)();
  try {
    return ResolvePolicy(kind, BaseSpec(config, probe->observation_space(), probe->action_space()));
  } catch (const UsageError& e) {
    throw ConfigError(std::string("config key 'policy.nm_size': ") + e.what());
  }
}

Json ResolveMetaRl(const Json& config) {
  if (!config.is_object()) throw ConfigError("a meta-RL experiment config must be a mapping");
  Json tree = config;
  Json head = TakeExperimentKeys(tree);
  const std::string root = StringKey(head, "_config_root", ".");
  if (tree.contains("env_config") && tree["env_config"].is_string()) {
    std::filesystem::path p = tree["env_config"].get<std::string>();
    if (p.is_relative()) p = std::filesystem::path(root) / "envs" / p;
    if (!std::filesystem::exists(p)) {
      throw ConfigError("config key 'env_config': file '" + p.string() +
                        "' does not exist (relative paths are under the configs' envs/ folder)");
    }
    tree["env_config"] = LoadYamlFile(p.string());
  }
  const MetaRlConfig c = MetaRlSchema().Parse(tree);
  const std::vector<std::string> policies = ParsePolicies(head);
  const std::string against = StringKey(head, "against", "spn");
  PolicyFromConfig(against, "against");
  for (const auto& p : policies) PolicySpec(c, ParsePolicyKind(p));  // env and sizes valid
  try {  // the environment has a task distribution (e.g. a cheetah config with task_set cavia)
    MakeTaskFamily(*MakeEnvironmentFactory(c)());
  } catch (const UsageError& e) {
    throw ConfigError(std::string("config key 'env_config': ") + e.what());
  }
  Json resolved = MetaRlSchema().ToJson(c);
  resolved["experiment"] = StringKey(head, "experiment", "metarl");
  resolved["kind"] = "metarl";
  if (head.contains("summary")) resolved["summary"] = StringKey(head, "summary", "");
  resolved["methods"] = policies;
  resolved["against"] = against;
  if (head.contains("reference")) resolved["reference"] = head["reference"];
  return resolved;
}

std::vector<std::string> MetaRlMethods(const Json& resolved) {
  return resolved.at("methods").get<std::vector<std::string>>();
}

experiment::RunResults RunMetaRl(const Json& resolved_in, const experiment::RunRequest& request) {
  Json tree = resolved_in;
  const Json head = TakeExperimentKeys(tree);
  const MetaRlConfig config = MetaRlSchema().Parse(tree);
  const std::string name = StringKey(head, "experiment", "metarl");
  const std::vector<std::string> policies =
      request.methods.empty() ? ParsePolicies(head) : request.methods;

  for (const auto& p : policies) {
    const PolicyKind kind = PolicyFromConfig(p, "methods");
    if (!request.quiet) {
      std::cerr << name << ": policy " << p << " has " << ParameterCount(PolicySpec(config, kind))
                << " parameters\n";
    }
  }
  const auto jobs = experiment::PlanRunJobs(request.out_dir, policies, request.seeds);

  std::atomic<int64_t> iterations_done{0};
  experiment::JobProgress progress;
  progress.label = name;
  progress.total = static_cast<int64_t>(jobs.size()) * config.iterations;
  progress.done = &iterations_done;
  progress.quiet = request.quiet || request.eval_only;
  // Under mpirun every rank runs the same jobs in the same order, their meta-updates split over
  // the ranks (meta_objective.h): runs one after another, threads inside each run.
  const bool distributed = evolution::WorldCommunicator().size() > 1;
  if (distributed) progress.quiet = progress.quiet || evolution::WorldCommunicator().rank() != 0;
  experiment::RunResults results = experiment::RunJobsSideBySide(
      jobs, distributed ? 1 : request.threads, progress, [&](const experiment::RunJob& job) {
        MetaRlJobSpec spec;
        spec.experiment = name;
        spec.config = &config;
        spec.policy = ParsePolicyKind(job.method);
        spec.seed = job.seed;
        spec.dir = job.dir;
        spec.resume = request.existing == experiment::ExistingDirectory::kResume;
        spec.eval_only = request.eval_only;
        // A run alone (or with spare threads) splits its meta-batch's tasks over them.
        spec.threads =
            distributed
                ? request.threads
                : std::max(1, request.threads / std::max<int>(1, static_cast<int>(jobs.size())));
        spec.iterations_done = &iterations_done;
        const MetaRlJobOutcome outcome = RunMetaRlJob(spec);
        return experiment::JobResult{outcome.status, outcome.message};
      });
  return results;
}

experiment::ReportResult ReportMetaRlKind(const std::vector<std::string>& dirs,
                                          const experiment::ReportRequest& request) {
  MetaRlReportOptions options;
  options.against = request.against;
  options.plots = request.plots;
  const MetaRlReport report = BuildMetaRlReport(dirs, options);
  return {report.markdown, report.plots};
}

std::vector<experiment::ExperimentKind::CatalogEntry> MetaRlCatalog() {
  return {{"policy", "spn", "meta-RL: standard policy network, two ReLU hidden layers (Ch. 4)"},
          {"policy", "npn", "meta-RL: neuromodulated policy network, NMLinear hidden layers"},
          {"policy", "spn-wide", "meta-RL: SPN control, wider layers to the NPN's size (§4.6.3)"},
          {"policy", "spn-deep", "meta-RL: SPN control, one more layer to the NPN's size"}};
}

}  // namespace

NEUROMOD_REGISTER_EXPERIMENT_KIND((experiment::ExperimentKind{
    "metarl",
    "neuromodulated meta-RL, CAVIA or MAML with a TRPO outer loop (Chapter 4)",
    {{"--iterations", "iterations"}, {"--algo", "algorithm"}},
    ResolveMetaRl,
    MetaRlMethods,
    RunMetaRl,
    ReportMetaRlKind,
    MetaRlCatalog,
    /*supports_eval_only=*/true,
    // The policy network and what sizes its input and output (the job also checks the
    // checkpoint's parameter count).
    {"env", "policy", "algorithm"}}));

NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "metarl-nav2d", "Chapter 4 meta-RL: 2D navigation, SPN vs NPN with CAVIA (Fig. 4.2a)",
    "experiments/metarl-nav2d.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "metarl-ct-d2", "Chapter 4 meta-RL: CT-graph depth 2, SPN vs NPN with CAVIA (Fig. 4.6a)",
    "experiments/metarl-ct-d2.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "metarl-ct-d3", "Chapter 4 meta-RL: CT-graph depth 3, SPN vs NPN with CAVIA (Fig. 4.6b)",
    "experiments/metarl-ct-d3.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "metarl-ct-d4",
    "Chapter 4 meta-RL: CT-graph depth 4, SPN, NPN and size-matched SPN controls (Figs. 4.6c, "
    "4.13)",
    "experiments/metarl-ct-d4.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "metarl-cheetah-dir",
    "Chapter 4 meta-RL: MuJoCo Half-Cheetah direction, SPN vs NPN with CAVIA (Fig. 4.2b-c)",
    "experiments/metarl-cheetah-dir.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "metarl-cheetah-vel",
    "Chapter 4 meta-RL: MuJoCo Half-Cheetah velocity, SPN vs NPN with CAVIA (Fig. 4.2b-c)",
    "experiments/metarl-cheetah-vel.yaml"}));

}  // namespace neuromod::metarl
