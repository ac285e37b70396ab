#include "neuromod/systems/penna/penna_analysis.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/files.h"
#include "neuromod/envs/tmaze/tmaze.h"
#include "neuromod/evolution/behaviour.h"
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
// The analysis re-evaluates on at least this many fresh trials (the run's own count if larger).
constexpr int kMinAnalysisTrials = 32;

// Records every non-input neuron's output per step of an episode, the reward of every episode,
// and the activations on the steps that see a reward cue or its absence: CT-graph, the step
// acting on a leaf image (the previous step entered the leaf; the image carries the cue when
// it was rewarded); T-maze, the step whose forward move enters a maze end (its view shows the
// end ahead, teal when it is the goal).
class ActivationRecorder : public evolution::StepObserver {
 public:
  ActivationRecorder(const evolution::TaskEnvironment& env, int neurons, bool cue_on_entry,
                     int trials, int episodes)
      : env_(env),
        cue_on_entry_(cue_on_entry),
        by_step_(static_cast<size_t>(neurons)),
        cue_(neurons),
        no_cue_(neurons),
        rewards_(static_cast<size_t>(trials), std::vector<double>(static_cast<size_t>(episodes))),
        final_state_(static_cast<size_t>(trials),
                     std::vector<std::string>(static_cast<size_t>(episodes))),
        final_observation_(static_cast<size_t>(trials),
                           std::vector<int>(static_cast<size_t>(episodes), -1)) {}

  void OnStep(int trial, int episode, int step, int observation, double, int64_t,
              const evolution::Network& net, double reward) override {
    const auto out = net.outputs();
    if (step == 0) previous_state_.clear();
    const std::string state(env_.state_name());
    const bool entered_end = state == "end" || state == "goal";
    const bool cue_step =
        cue_on_entry_ ? entered_end : (previous_state_ == "end" || previous_state_ == "goal");
    const bool cue = cue_on_entry_ ? reward > 0 : previous_reward_ > 0;
    for (size_t k = 0; k < by_step_.size() && k < out.size(); ++k) {
      auto& steps = by_step_[k];
      if (step < kMaxSteps) {
        if (steps.size() <= static_cast<size_t>(step)) steps.resize(static_cast<size_t>(step) + 1);
        steps[static_cast<size_t>(step)].push_back(std::abs(out[k]));
      }
      if (cue_step) (cue ? cue_ : no_cue_)[k].push_back(out[k]);
    }
    const auto t = static_cast<size_t>(trial), e = static_cast<size_t>(episode);
    if (step == 0) rewards_[t][e] = 0.0;
    rewards_[t][e] += reward;
    // The CT-graph returns the agent home on the step after a leaf (or a crash): the episode's
    // final state is the one it ended from.
    final_state_[t][e] = step > 0 && state == "home" ? previous_state_ : state;
    final_observation_[t][e] = observation;
    previous_state_ = state;
    previous_reward_ = reward;
  }

  const evolution::TaskEnvironment& env_;
  bool cue_on_entry_;
  std::vector<std::vector<std::vector<double>>> by_step_;  // [neuron][step] → |activations|
  std::vector<std::vector<double>> cue_, no_cue_;          // [neuron] → activations
  std::vector<std::vector<double>> rewards_;               // [trial][episode]
  std::vector<std::vector<std::string>> final_state_;      // state after the episode's last step
  std::vector<std::vector<int>> final_observation_;        // observation of the last step
  std::string previous_state_;
  double previous_reward_ = 0.0;
};

// T-maze observation ids (envs/tmaze): (goal · cells + corridor cell) · 4 + orientation, the
// crash screen last. Labels "(row,col)O gG".
std::vector<std::array<int, 2>> TMazeCells() {
  std::vector<std::array<int, 2>> cells;
  for (int r = 0; r < envs::tmaze::kRows; ++r) {
    for (int c = 0; c < envs::tmaze::kCols; ++c) {
      if (envs::tmaze::IsCorridor(r, c)) cells.push_back({r, c});
    }
  }
  return cells;
}

struct TMazeView {
  int goal = -1, row = -1, col = -1, orientation = -1;  // goal −1: the crash screen
};

TMazeView DecodeTMazeId(int id, int num_ids) {
  static const auto cells = TMazeCells();
  const int n = static_cast<int>(cells.size());
  if (id < 0 || id >= num_ids - 1) return {};
  const auto& cell = cells[static_cast<size_t>((id / 4) % n)];
  return {id / (4 * n), cell[0], cell[1], id % 4};
}

int EncodeTMazeId(int goal, int row, int col, int orientation) {
  static const auto cells = TMazeCells();
  for (size_t i = 0; i < cells.size(); ++i) {
    if (cells[i][0] == row && cells[i][1] == col) {
      return (goal * static_cast<int>(cells.size()) + static_cast<int>(i)) * 4 + orientation;
    }
  }
  return -1;
}

// The maze end ahead of an approach view ((3,1)S → 0, (3,5)S → 1, (1,1)N → 2, (1,5)N → 3), or −1.
int TMazeEndAhead(const TMazeView& v) {
  for (int g = 0; g < envs::tmaze::kNumGoals; ++g) {
    const auto& end = envs::tmaze::kGoalCells[static_cast<size_t>(g)];
    const int dr = end[0] - v.row, dc = end[1] - v.col;
    const int o = dr == -1 && dc == 0 ? 0 : (dr == 0 && dc == 1 ? 1 : (dr == 1 && dc == 0 ? 2 : 3));
    if (std::abs(dr) + std::abs(dc) == 1 && o == v.orientation) return g;
  }
  return -1;
}

std::string ObservationLabel(bool tmaze, int id, int num_ids) {
  if (!tmaze) return std::to_string(id);
  const TMazeView v = DecodeTMazeId(id, num_ids);
  if (v.goal < 0) return "crash";
  static constexpr std::array<char, 4> kNames{'N', 'E', 'S', 'W'};
  return internal::Concat("(", v.row, ",", v.col, ")", kNames[static_cast<size_t>(v.orientation)],
                          " g", v.goal);
}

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
  evolution::ScheduleOptions schedule_options = options.evolution.schedule;
  schedule_options.trials = std::max(schedule_options.trials, kMinAnalysisTrials);
  const auto schedule = evolution::DrawSchedule(schedule_options, schedule_rng);
  auto env = evolution::MakeTaskEnvironment(options.env_name, options.env_config);
  const bool tmaze = options.env_name == "tmaze";
  ActivationRecorder recorder(*env, genome.targets(), tmaze, schedule_options.trials, e.episodes);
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
    chart.title = tmaze
                      ? "activation on the view of a maze end ahead, teal (goal) / not (mean ± sd)"
                      : "activation on a leaf image with / without the reward cue (mean ± sd)";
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

  // Goal switching (Figs. 3.1, 3.9): per task of a trial, whether and how fast the goal is found.
  const evolution::BehaviourSummary behaviour =
      evolution::SummariseBehaviour(schedule, e.episodes, recorder.rewards_);
  {
    std::ostringstream csv;
    csv << "trial,episode,goal,reward,final_state" << (tmaze ? ",end_reached" : "") << "\n";
    for (size_t t = 0; t < schedule.size(); ++t) {
      size_t task = 0;
      for (int ep = 0; ep < e.episodes; ++ep) {
        while (task < schedule[t].switches.size() && schedule[t].switches[task] == ep) ++task;
        const auto epi = static_cast<size_t>(ep);
        csv << t << "," << ep << "," << schedule[t].goals[task] << "," << recorder.rewards_[t][epi]
            << "," << recorder.final_state_[t][epi];
        if (tmaze) {
          const std::string& st = recorder.final_state_[t][epi];
          const int end = st == "goal" || st == "end"
                              ? TMazeEndAhead(DecodeTMazeId(recorder.final_observation_[t][epi],
                                                            env->num_observations()))
                              : -1;
          csv << "," << end;
        }
        csv << "\n";
      }
    }
    WriteFileAtomic(plots_dir + "/behaviour.csv", csv.str());
  }
  report::SmallMultiples trials_grid;
  trials_grid.title = "reward per episode, first trials (dashed: switches)";
  trials_grid.columns = 2;
  for (size_t t = 0; t < std::min<size_t>(4, schedule.size()); ++t) {
    report::LinePlot panel;
    panel.title = "trial " + std::to_string(t);
    panel.x_label = "episode";
    panel.y_label = "reward";
    panel.y_min = -0.5;
    panel.y_max = 1.0;
    panel.legend = report::LegendPosition::kNone;
    for (int sw : schedule[t].switches) panel.vertical_lines.push_back(sw - 0.5);
    report::Series s;
    for (int ep = 0; ep < e.episodes; ++ep) {
      s.x.push_back(ep);
      s.y.push_back(recorder.rewards_[t][static_cast<size_t>(ep)]);
    }
    panel.series.push_back(s);
    trials_grid.panels.push_back(panel);
  }
  const std::string trials_path = plots_dir + "/reward_per_episode_trials.png";
  report::RenderSmallMultiples(trials_grid, trials_path);
  out.plots.push_back(trials_path);
  // The network's input for every observation (the transformed latent): what the controller can
  // tell apart.
  const evolution::InputTable& inputs = run.evolution().inputs();
  {
    std::ostringstream csv;
    csv << "id,label";
    for (int i = 0; i < inputs.num_inputs; ++i) csv << ",x" << i;
    csv << "\n";
    for (int id = 0; id < env->num_observations(); ++id) {
      csv << id << ",\"" << ObservationLabel(tmaze, id, env->num_observations()) << "\"";
      for (int i = 0; i < inputs.num_inputs; ++i) csv << "," << inputs.row(id)[i];
      csv << "\n";
    }
    WriteFileAtomic(plots_dir + "/network_inputs.csv", csv.str());
  }
  // T-maze: how different the inputs of an approach view are with the teal cue (that end is the
  // goal) and without it (another end is) — zero means no controller can see the reward cue.
  std::string cue_line;
  if (tmaze) {
    double min_l1 = INFINITY, sum_l1 = 0.0;
    int pairs = 0;
    static constexpr std::array<std::array<int, 3>, 4> kApproach{
        {{3, 1, 2}, {3, 5, 2}, {1, 1, 0}, {1, 5, 0}}};
    for (int end = 0; end < envs::tmaze::kNumGoals; ++end) {
      const auto& a = kApproach[static_cast<size_t>(end)];
      const float* with_cue = inputs.row(EncodeTMazeId(end, a[0], a[1], a[2]));
      for (int other = 0; other < envs::tmaze::kNumGoals; ++other) {
        if (other == end) continue;
        const float* without = inputs.row(EncodeTMazeId(other, a[0], a[1], a[2]));
        double l1 = 0.0;
        for (int i = 0; i < inputs.num_inputs; ++i) l1 += std::abs(with_cue[i] - without[i]);
        min_l1 = std::min(min_l1, l1);
        sum_l1 += l1;
        ++pairs;
      }
    }
    std::ostringstream line;
    line << " Reward cue in the inputs: L1 distance between an approach view's input with and "
            "without the teal goal, over the 4 ends × 3 other goals: mean "
         << sum_l1 / pairs << ", min " << min_l1 << " (inputs in [0, 1], " << inputs.num_inputs
         << " of them; network_inputs.csv).";
    cue_line = line.str();
  }

  std::ostringstream md;
  md << "Network analysis (" << run_dir << ", best genome of generation "
     << best.value("generation", -1) << "): " << targets << " non-input neurons ("
     << targets - modulatory << " standard incl. the output, " << modulatory << " modulatory), "
     << connections << " connections; rule A " << phenotype.a << ", B " << phenotype.b << ", C "
     << phenotype.c << ", D " << phenotype.d << ", η " << phenotype.eta
     << ". Re-evaluated on a fresh schedule of " << schedule.size() << " trials: fitness "
     << result.fitness << " (optimal " << optimal << ")." << cue_line
     << "\n\nGoal switching (behaviour.csv; a task is the stretch between switches):\n\n"
     << evolution::BehaviourTable(behaviour)
     << "\nSwitches after which the new goal was found within its task: "
     << std::lround(behaviour.switches_followed * behaviour.switches) << " of "
     << behaviour.switches << ".\n";
  out.markdown = md.str();
  return out;
}

}  // namespace neuromod::systems::penna
