// tools/penna_tmaze_controller.py builds PENN-A networks by hand for the double T-maze (issue 19
// §4). Here its genomes are built from inputs in which the views it must detect are separable
// (an indicator feature each, plus random features), and scored by neuromod's evaluator on the
// penna-tmaze trial schedule (3 tasks × 50 episodes, the segments switch rule, 3 passes, noise
// 0.001): the search network, without a modulatory neuron, reaches the ideal searcher's
// optimum; the fixed path reaches a quarter of the goals.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "neuromod/core/config_io.h"
#include "neuromod/core/rng.h"
#include "neuromod/envs/tmaze/tmaze.h"
#include "neuromod/evolution/evaluate.h"
#include "neuromod/evolution/genome_io.h"
#include "neuromod/evolution/network.h"
#include "neuromod/evolution/schedule.h"
#include "neuromod/evolution/task_env.h"
#include "testing/cli.h"

namespace neuromod::evolution {
namespace {
namespace penna_tmaze_controller_test {
namespace fs = std::filesystem;
namespace tmaze = envs::tmaze;

// The T-maze observation ids of the PENN-A adapter (docs/penna.md, the analysis's
// network_inputs.csv): (goal · cells + corridor cell) · 4 + orientation, the crash screen last.
struct View {
  int goal, row, col, orientation;
};
std::vector<View> Views() {
  std::vector<std::array<int, 2>> cells;
  for (int r = 0; r < tmaze::kRows; ++r) {
    for (int c = 0; c < tmaze::kCols; ++c) {
      if (tmaze::IsCorridor(r, c)) cells.push_back({r, c});
    }
  }
  std::vector<View> views;
  for (int g = 0; g < tmaze::kNumGoals; ++g) {
    for (const auto& cell : cells) {
      for (int o = 0; o < 4; ++o) views.push_back({g, cell[0], cell[1], o});
    }
  }
  return views;
}

// The maze end an approach view faces ((3,1)S → 0, (3,5)S → 1, (1,1)N → 2, (1,5)N → 3), or −1.
int EndAhead(const View& v) {
  if (v.row == 3 && v.orientation == tmaze::kSouth) return v.col == 1 ? 0 : (v.col == 5 ? 1 : -1);
  if (v.row == 1 && v.orientation == tmaze::kNorth) return v.col == 1 ? 2 : (v.col == 5 ? 3 : -1);
  return -1;
}

TEST(PennaTMazeController, SearchWithoutModulationReachesTheOptimum) {
  auto maze = MakeTaskEnvironment(
      "tmaze", LoadYamlFile(std::string(NEUROMOD_SOURCE_DIR) + "/configs/envs/tmaze/penna.yaml"));
  const std::vector<View> views = Views();
  ASSERT_EQ(static_cast<int>(views.size()) + 1, maze->num_observations());  // + the crash screen
  // Inputs: x0 a junction ahead, x1 a maze end ahead, x2 a maze end ahead without the cue,
  // x3..x7 uniform noise (a detector has to ignore them).
  const int n = maze->num_observations();
  InputTable inputs{8, std::vector<float>(static_cast<size_t>(8 * n), 0.0f)};
  Rng rng(11);
  const fs::path dir = fs::temp_directory_path() / "penna_tmaze_controller_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ostringstream csv;
  csv << "id,label,x0,x1,x2,x3,x4,x5,x6,x7\n";
  static constexpr std::array<char, 4> kNames{'N', 'E', 'S', 'W'};
  for (int id = 0; id < n; ++id) {
    float* x = inputs.values.data() + static_cast<size_t>(id) * 8;
    for (int i = 3; i < 8; ++i) x[i] = static_cast<float>(rng.Uniform());
    if (id == n - 1) {
      csv << id << ",\"crash\"";
    } else {
      const View& v = views[static_cast<size_t>(id)];
      const bool junction = (v.row == 2 && v.col == 3 && v.orientation == tmaze::kSouth) ||
                            (v.row == 2 && v.col == 1 && v.orientation == tmaze::kWest) ||
                            (v.row == 2 && v.col == 5 && v.orientation == tmaze::kEast);
      const int end = EndAhead(v);
      x[0] = junction ? 1.0f : 0.0f;
      x[1] = end >= 0 ? 1.0f : 0.0f;
      x[2] = end >= 0 && end != v.goal ? 1.0f : 0.0f;
      csv << id << ",\"(" << v.row << "," << v.col << ")"
          << kNames[static_cast<size_t>(v.orientation)] << " g" << v.goal << "\"";
    }
    for (int i = 0; i < 8; ++i) csv << "," << x[i];
    csv << "\n";
  }
  std::ofstream(dir / "network_inputs.csv") << csv.str();
  const auto tool = neuromod::testing::RunCommand(
      std::string(NEUROMOD_TOOLS_PYTHON) + " " + std::string(NEUROMOD_SOURCE_DIR) +
      "/tools/penna_tmaze_controller.py --inputs " + (dir / "network_inputs.csv").string() +
      " --genomes-only " + (dir / "genomes").string());
  ASSERT_EQ(tool.status, 0) << tool.out << tool.err;
  EXPECT_NE(tool.out.find("| F | a maze end ahead without the teal cue |"), std::string::npos)
      << tool.out;

  ScheduleOptions schedule_options;
  schedule_options.trials = 32;
  schedule_options.episodes = 50;
  schedule_options.tasks = 3;
  schedule_options.rule = SwitchRule::kSegments;
  Rng schedule_rng(5);
  const std::vector<Trial> schedule = DrawSchedule(schedule_options, schedule_rng);
  const double optimum = OptimalFitness(schedule, 50, 4, 1.0);
  auto score = [&](const std::string& kind, int* modulatory) {
    std::ifstream in(dir / "genomes" / (kind + ".json"));
    const Genome genome = GenomeFromJson(Json::parse(in)["genome"], kind + ".json");
    *modulatory = 0;
    for (auto t : genome.types) *modulatory += t == NeuronType::kModulatory;
    Network network;
    return EvaluateIndividual(MakePhenotype(genome), *maze, schedule, 50, inputs, {3, 0.001f, 100},
                              7, network)
        .fitness;
  };
  int modulatory = -1;
  const double search = score("search", &modulatory);
  EXPECT_EQ(modulatory, 0);
  EXPECT_GE(search, 0.95 * optimum) << "optimum " << optimum;
  const double fixed = score("fixed", &modulatory);
  EXPECT_EQ(modulatory, 0);
  EXPECT_LT(fixed, 0.4 * optimum) << "optimum " << optimum;
  EXPECT_GT(fixed, 0.0);  // crash-free: it reaches an end every episode
  fs::remove_all(dir);
}

}  // namespace penna_tmaze_controller_test
}  // namespace
}  // namespace neuromod::evolution
