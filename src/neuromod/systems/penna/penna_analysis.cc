#include "neuromod/systems/penna/penna_analysis.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/files.h"
#include "neuromod/evolution/genome_io.h"
#include "neuromod/experiment/run_checkpoint.h"
#include "neuromod/metrics/statistics.h"
#include "neuromod/report/plots.h"
#include "neuromod/systems/penna/penna_experiment.h"

namespace neuromod::systems::penna {
namespace fs = std::filesystem;
namespace {

constexpr uint64_t kAnalysisStream = 99;
constexpr int kMaxSteps = 16;

// Records every non-input neuron's output per step of an episode, and at the steps that see a
// leaf image, whether it carried the reward cue (the previous step was rewarded).
class ActivationRecorder : public evolution::StepObserver {
 public:
  ActivationRecorder(const evolution::TaskEnvironment& env, int neurons)
      : env_(env), by_step_(static_cast<size_t>(neurons)), cue_(neurons), no_cue_(neurons) {}

  void OnStep(int, int, int step, int, double, int64_t, const evolution::Network& net,
              double reward) override {
    const auto out = net.outputs();
    if (step == 0) previous_state_.clear();
    for (size_t k = 0; k < by_step_.size() && k < out.size(); ++k) {
      auto& steps = by_step_[k];
      if (step < kMaxSteps) {
        if (steps.size() <= static_cast<size_t>(step)) steps.resize(static_cast<size_t>(step) + 1);
        steps[static_cast<size_t>(step)].push_back(std::abs(out[k]));
      }
      if (previous_state_ == "end" || previous_state_ == "goal") {
        (previous_reward_ > 0 ? cue_ : no_cue_)[k].push_back(out[k]);
      }
    }
    previous_state_ = std::string(env_.state_name());
    previous_reward_ = reward;
  }

  const evolution::TaskEnvironment& env_;
  std::vector<std::vector<std::vector<double>>> by_step_;  // [neuron][step] → |activations|
  std::vector<std::vector<double>> cue_, no_cue_;          // [neuron] → activations
  std::string previous_state_;
  double previous_reward_ = 0.0;
};

std::string NeuronLabel(const evolution::Genome& g, int row) {
  if (row < g.num_inputs) return "in" + std::to_string(row);
  if (row == g.num_inputs) return "bias";
  if (row < g.input_rows() + g.num_outputs) return "out";
  return std::string(
             g.types[static_cast<size_t>(row)] == evolution::NeuronType::kModulatory ? "M" : "S") +
         std::to_string(row);
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return metrics::SortedQuantile(v, q);
}

}  // namespace

NetworkAnalysis AnalyseBestNetwork(const std::string& run_dir, const std::string& plots_dir) {
  for (const char* f : {"config.yaml", "best_genome.json"}) {
    if (!fs::exists(run_dir + "/" + f)) throw RuntimeFailure(run_dir + "/" + f + " is missing");
  }
  Json config = LoadYamlFile(run_dir + "/config.yaml");
  const uint64_t run_seed = config.value("run_seed", uint64_t{0});
  config.erase("run_seed");
  config.erase("evolution_seed");
  const PennaExperiment e = ParsePennaExperiment(config);
  const PennaOptions options = ToPennaOptions(e, run_seed, 1);
  evolution::Communicator single;
  PennaRun run(options, single);
  const auto snapshot = experiment::RunCheckpoint(run_dir).Load();
  if (!snapshot) throw RuntimeFailure(run_dir + " has no checkpoint (autoencoder weights)");
  {
    std::ifstream in(snapshot->dir + "/autoencoder.pt", std::ios::binary);
    run.autoencoder().Load(in);
  }
  run.evolution().EncodeObservations();
  Json best;
  try {
    best = Json::parse(ReadFile(run_dir + "/best_genome.json"));
  } catch (const Json::exception& error) {
    throw RuntimeFailure(run_dir + "/best_genome.json is malformed: " + error.what());
  }
  const evolution::Genome genome =
      evolution::GenomeFromJson(best.value("genome", Json()), run_dir + "/best_genome.json");
  if (genome.num_inputs != options.evolution.ga.num_inputs) {
    throw RuntimeFailure(run_dir + "/best_genome.json does not fit the run's network inputs");
  }
  const evolution::Phenotype phenotype = evolution::MakePhenotype(genome, e.plasticity);
  const uint64_t seed = DeriveSeed(options.evolution.seed, kAnalysisStream);
  Rng schedule_rng(seed);
  const auto schedule = evolution::DrawSchedule(options.evolution.schedule, schedule_rng);
  auto env = evolution::MakeTaskEnvironment(options.env_name, options.env_config);
  ActivationRecorder recorder(*env, genome.targets());
  evolution::Network network(64, options.evolution.evaluation.precision);
  const auto result = evolution::EvaluateIndividual(
      phenotype, *env, schedule, e.episodes, run.evolution().inputs(), options.evolution.evaluation,
      DeriveSeed(seed, 1), network, nullptr, &recorder);
  const double optimal =
      evolution::OptimalFitness(schedule, e.episodes, options.evolution.schedule.num_goals, 1.0);

  NetworkAnalysis out;
  fs::create_directories(plots_dir);
  const int targets = genome.targets();
  // Fig. 3.7.
  report::SmallMultiples grid;
  grid.title = "|activation| per step of an episode (mean, 10-90% band), best genome";
  grid.columns = std::min(4, targets);
  for (int k = 0; k < targets; ++k) {
    report::LinePlot panel;
    panel.title = NeuronLabel(genome, genome.input_rows() + k);
    panel.x_label = "step";
    panel.y_label = "|activation|";
    panel.y_min = 0.0;
    panel.y_max = 1.0;
    panel.legend = report::LegendPosition::kNone;
    report::Series s;
    const auto& steps = recorder.by_step_[static_cast<size_t>(k)];
    for (size_t t = 0; t < steps.size(); ++t) {
      if (steps[t].empty()) continue;
      s.x.push_back(static_cast<double>(t));
      s.y.push_back(metrics::Mean(steps[t]));
      s.lo.push_back(Quantile(steps[t], 0.1));
      s.hi.push_back(Quantile(steps[t], 0.9));
    }
    panel.series.push_back(s);
    grid.panels.push_back(panel);
  }
  const std::string location = plots_dir + "/neuron_activation_per_step.png";
  report::RenderSmallMultiples(grid, location);
  out.plots.push_back(location);
  // Fig. 3.8.
  bool any_cue = false;
  for (int k = 0; k < targets; ++k) {
    any_cue = any_cue || !recorder.cue_[static_cast<size_t>(k)].empty() ||
              !recorder.no_cue_[static_cast<size_t>(k)].empty();
  }
  if (any_cue) {
    report::BarChart chart;
    chart.title = "activation on a leaf image with / without the reward cue (mean ± sd)";
    chart.x_label = "neuron";
    chart.y_label = "activation";
    chart.y_min = -1.0;
    chart.y_max = 1.0;
    report::BarGroup cue{"reward cue", {}, {}, std::nullopt};
    report::BarGroup none{"no reward cue", {}, {}, std::nullopt};
    for (int k = 0; k < targets; ++k) {
      chart.categories.push_back(NeuronLabel(genome, genome.input_rows() + k));
      const auto add = [](report::BarGroup& group, const std::vector<double>& values) {
        group.values.push_back(values.empty() ? 0.0 : metrics::Mean(values));
        group.errors.push_back(values.size() > 1 ? metrics::SampleStd(values) : 0.0);
      };
      add(cue, recorder.cue_[static_cast<size_t>(k)]);
      add(none, recorder.no_cue_[static_cast<size_t>(k)]);
    }
    chart.groups = {cue, none};
    const std::string path = plots_dir + "/reward_cue_activations.png";
    report::RenderBarChart(chart, path);
    out.plots.push_back(path);
  }
  // The evolved network.
  report::Heatmap heatmap;
  heatmap.title = "evolved network: born weights (source row → target column; blank = absent)";
  heatmap.x_label = "target neuron";
  heatmap.y_label = "source neuron";
  heatmap.colorbar_label = "weight";
  heatmap.colormap = report::Colormap::kBlueWhiteRed;
  heatmap.v_min = -10.0;
  heatmap.v_max = 10.0;
  int connections = 0, modulatory = 0;
  for (int r = 0; r < genome.rows(); ++r) {
    heatmap.row_labels.push_back(NeuronLabel(genome, r));
    std::vector<double> row;
    for (int c = 0; c < targets; ++c) {
      const size_t i =
          static_cast<size_t>(r) * static_cast<size_t>(phenotype.stride) + static_cast<size_t>(c);
      const bool present = phenotype.active[i] != 0.0f;
      connections += present ? 1 : 0;
      row.push_back(present ? phenotype.weights[i] : std::nan(""));
    }
    heatmap.values.push_back(row);
  }
  for (int c = 0; c < targets; ++c) {
    heatmap.column_labels.push_back(NeuronLabel(genome, genome.input_rows() + c));
  }
  modulatory = genome.CountType(evolution::NeuronType::kModulatory);
  const std::string network_path = plots_dir + "/evolved_network.png";
  report::RenderHeatmap(heatmap, network_path, 22);
  out.plots.push_back(network_path);

  std::ostringstream md;
  md << "Network analysis (" << run_dir << ", best genome of generation "
     << best.value("generation", -1) << "): " << targets << " non-input neurons ("
     << targets - modulatory << " standard incl. the output, " << modulatory << " modulatory), "
     << connections << " connections; rule A " << phenotype.a << ", B " << phenotype.b << ", C "
     << phenotype.c << ", D " << phenotype.d << ", η " << phenotype.eta
     << ". Re-evaluated on a fresh schedule of " << schedule.size() << " trials: fitness "
     << result.fitness << " (optimal " << optimal << ").\n";
  out.markdown = md.str();
  return out;
}

}  // namespace neuromod::systems::penna
