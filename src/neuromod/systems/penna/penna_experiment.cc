#include "neuromod/systems/penna/penna_experiment.h"

#include <filesystem>

#include "neuromod/core/config_io.h"
#include "neuromod/env/registry.h"
#include "neuromod/evolution/task_env.h"

namespace neuromod::systems::penna {
namespace {

using E = PennaExperiment;

Check<double> Probability() { return InRange(0.0, 1.0); }

const Schema<evolution::GaOptions>& GaSchema() {
  using G = evolution::GaOptions;
  static const auto* s =
      &(new Schema<G>)
           ->Add("segment_size", &G::segment_size, "tournament segment size (children per winner)",
                 AtLeast(1))
           .Add("crossover_probability", &G::crossover_probability,
                "probability that a child is a crossover child", Probability())
           .Add("elitism", &G::elitism, "keep the best individual unchanged")
           .Add("precision", &G::precision, "mutation precision P of offspring", Positive())
           .Add("initial_precision", &G::initial_precision,
                "mutation precision of the generation-0 genomes", Positive());
  return *s;
}

const Schema<evolution::TopologyOptions>& TopologySchema() {
  using T = evolution::TopologyOptions;
  static const auto* s = &(new Schema<T>)
                              ->Add("insert_probability", &T::insert_probability,
                                    "neuron insertion per child", Probability())
                              .Add("modulatory_insert_share", &T::modulatory_insert_share,
                                   "share of inserted neurons that are modulatory", Probability())
                              .Add("duplicate_probability", &T::duplicate_probability,
                                   "neuron duplication per child", Probability())
                              .Add("delete_probability", &T::delete_probability,
                                   "neuron deletion per child", Probability());
  return *s;
}

const Schema<AutoencoderOptions>& AutoencoderSchema() {
  using A = AutoencoderOptions;
  static const auto* s =
      &(new Schema<A>)
           ->Add("kind", &A::kind, "fc (Table 3.1, SGD + MSE) or conv (Table 3.2, RMSprop + BCE)",
                 OneOf({"fc", "conv"}))
           .Add("learning_rate", &A::learning_rate, "optimiser learning rate", Positive())
           .Add("momentum", &A::momentum, "SGD momentum (fc)", InHalfOpen(0.0, 1.0))
           .Add("epochs", &A::epochs, "training epochs per generation", AtLeast(0))
           .Add("batches_per_epoch", &A::batches_per_epoch, "batches per epoch", AtLeast(1))
           .Add("batch_size", &A::batch_size, "distinct buffer slots per batch", AtLeast(1))
           .Add("deduplicate_batches", &A::deduplicate_batches,
                "one forward/backward per distinct observation, loss weighted by its count")
           .Add("fused", &A::fused,
                "hand-differentiated fc and conv steps (false: LibTorch autograd)");
  return *s;
}

}  // namespace

Check<double> Positive() {
  return [](const double& v) -> std::optional<std::string> {
    if (v > 0.0) return std::nullopt;
    return std::string("a value > 0");
  };
}

const Schema<PennaExperiment>& PennaExperimentSchema() {
  static const auto* s =
      &(new Schema<E>)
           ->Add("experiment", &E::experiment, "experiment name")
           .Add("summary", &E::summary, "one-line description")
           .Add("methods", &E::methods, "methods to run (penna)",
                Check<std::vector<std::string>>(
                    [](const std::vector<std::string>& m) -> std::optional<std::string> {
                      if (m.empty()) return std::string("a non-empty list of: penna");
                      for (const auto& x : m) {
                        if (x != "penna") return std::string("a list of: penna");
                      }
                      return std::nullopt;
                    }))
           .Add("env", &E::env, "environment (ctgraph or tmaze)", OneOf({"ctgraph", "tmaze"}))
           .Add("env_config", &E::env_config,
                "environment config: a file under configs/envs/ or a mapping")
           .Add("seed", &E::seed, "evolution seed of run seed 0 (run seed k uses seed + k)")
           .Add("generations", &E::generations, "generations", AtLeast(1))
           .Add("population", &E::population, "population size", AtLeast(1))
           .Add("trials", &E::trials, "trials per evaluation", AtLeast(1))
           .Add("episodes", &E::episodes, "episodes per trial", AtLeast(1))
           .Add("tasks", &E::tasks, "tasks (goals) per trial", AtLeast(1))
           .Add("switch_rule", &E::switch_rule,
                "ctgraph: one switch uniform in the middle third; segments: the T-maze rule",
                OneOf({"ctgraph", "segments"}))
           .Add("standard_neurons", &E::standard_neurons, "initial standard hidden neurons",
                AtLeast(0))
           .Add("modulatory_neurons", &E::modulatory_neurons, "initial modulatory neurons",
                AtLeast(0))
           .Add("passes", &E::passes, "synchronous network passes per environment step", AtLeast(1))
           .Add("noise", &E::noise, "transmission noise ν (uniform in ±ν)", InRange(0.0, 1.0))
           .Add("precision", &E::precision,
                "network arithmetic: float (float32, fast) or reference (float64 activations as "
                "the authors' numpy code)",
                OneOf({"float", "reference"}))
           .Add("plasticity", &E::plasticity, "neuromodulated Hebbian plasticity on")
           .AddSection("ga", &E::ga, GaSchema(), "genetic algorithm")
           .Add("buffer_factor", &E::buffer_factor,
                "observation buffer capacity = population × episodes × this", AtLeast(1))
           .Add("train_extractor", &E::train_extractor, "train the autoencoder every generation")
           .AddSection("autoencoder", &E::autoencoder, AutoencoderSchema(), "feature extractor")
           .Add("checkpoint_interval", &E::checkpoint_interval, "generations between checkpoints",
                AtLeast(1))
           .Add("stop_after_generations", &E::stop_after_generations,
                "end this invocation after N generations, checkpointed, as if stopped (0 = off)",
                AtLeast(0))
           .Add("target_fraction", &E::target_fraction,
                "target: best fitness >= this × optimal fitness", InRange(0.0, 1.0))
           .Add("reference", &E::reference, "the thesis's figures, printed by the report")
           .Validate([](const E& e, const std::string& prefix) {
             if (e.population < e.ga.segment_size) {
               throw ConfigError(
                   internal::Concat("config key '", prefix, "population': value ", e.population,
                                    " is not allowed; expected at least ga.segment_size (",
                                    e.ga.segment_size, "), one tournament segment"));
             }
           });
  return *s;
}

PennaExperiment ParsePennaExperiment(const Json& config) {
  Json tree = config;
  if (tree.is_object()) {
    tree.erase("kind");
    tree.erase("_config_root");
  }
  // The topology operators sit one level below the ga section.
  Json topology = Json::object();
  if (tree.contains("ga") && tree["ga"].is_object() && tree["ga"].contains("topology")) {
    topology = tree["ga"]["topology"];
    tree["ga"].erase("topology");
  }
  PennaExperiment e = PennaExperimentSchema().Parse(tree);
  e.ga.topology = TopologySchema().Parse(topology, "ga.topology.");
  return e;
}

Json ResolvePennaExperiment(const Json& config, const std::string& config_root) {
  PennaExperiment e = ParsePennaExperiment(config);
  // The environment's config, in full.
  Json env_config = e.env_config;
  if (env_config.is_string()) {
    std::filesystem::path p(env_config.get<std::string>());
    if (p.is_relative()) p = std::filesystem::path(config_root) / "envs" / p;
    if (!std::filesystem::is_regular_file(p)) {
      throw ConfigError("config key 'env_config': value \"" + env_config.get<std::string>() +
                        "\" is not a file (looked for " + p.string() + ")");
    }
    env_config = LoadYamlFile(p.string());
  } else if (!env_config.is_object()) {
    throw ConfigError("config key 'env_config': value " + env_config.dump() +
                      " is not allowed; expected a file name under configs/envs/ or a mapping");
  }
  const auto& type = env::EnvironmentRegistry::Global().Get(e.env, "environment");
  try {
    e.env_config = type.resolve(env_config);
  } catch (const ConfigError& error) {
    throw ConfigError(std::string("env_config: ") + error.what());
  }
  // Everything the run checks at construction, checked now (nothing is written yet).
  try {
    const PennaOptions o = ToPennaOptions(e, 0, 1);
    evolution::ValidateGaOptions(o.evolution.ga);
    evolution::ValidateScheduleOptions(o.evolution.schedule);
    if (e.tasks > o.evolution.schedule.num_goals) {
      throw UsageError(internal::Concat(e.tasks, " tasks need as many goals; the environment has ",
                                        o.evolution.schedule.num_goals));
    }
  } catch (const UsageError& error) {
    throw ConfigError(std::string("config keys population/trials/episodes/tasks/switch_rule: ") +
                      error.what());
  }
  if (e.autoencoder.kind == "conv") {
    const auto shape =
        evolution::MakeTaskEnvironment(e.env, e.env_config)->observation_space().shape;
    if (shape != std::vector<int64_t>{32, 32, 3}) {
      throw ConfigError("config key 'autoencoder.kind': value \"conv\" is not allowed for " +
                        e.env + "; the conv autoencoder (Table 3.2) takes 32×32 RGB observations");
    }
  }
  Json resolved = PennaExperimentSchema().ToJson(e);
  resolved["kind"] = "penna";
  resolved["ga"]["topology"] = TopologySchema().ToJson(e.ga.topology);
  return resolved;
}

PennaOptions ToPennaOptions(const PennaExperiment& e, uint64_t run_seed, int threads) {
  PennaOptions o;
  o.env_name = e.env;
  o.env_config = e.env_config;
  o.threads = threads;
  const auto env = evolution::MakeTaskEnvironment(e.env, e.env_config);
  auto& v = o.evolution;
  v.ga = e.ga;
  v.ga.population = e.population;
  v.ga.num_inputs = e.autoencoder.kind == "fc" ? 16 : 8;  // the autoencoders' latent sizes
  v.ga.standard_neurons = e.standard_neurons;
  v.ga.modulatory_neurons = e.modulatory_neurons;
  v.generations = e.generations;
  v.seed = e.seed + run_seed;
  v.schedule = {e.trials, e.episodes, e.tasks, env->num_goals(),
                e.switch_rule == "segments" ? evolution::SwitchRule::kSegments
                                            : evolution::SwitchRule::kCtGraph};
  v.evaluation.passes = e.passes;
  v.evaluation.noise = static_cast<float>(e.noise);
  v.evaluation.precision =
      e.precision == "reference" ? evolution::Precision::kReference : evolution::Precision::kFloat;
  v.plasticity = e.plasticity;
  v.buffer_factor = e.buffer_factor;
  v.train_extractor = e.train_extractor;
  o.autoencoder = e.autoencoder;
  o.autoencoder.observation_shape = env->observation_space().shape;
  return o;
}

}  // namespace neuromod::systems::penna
