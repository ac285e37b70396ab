#include "neuromod/systems/penna/penna.h"

#include "neuromod/nn/libtorch.h"
#include "neuromod/nn/runtime.h"

namespace neuromod::systems::penna {
namespace {
constexpr uint64_t kAutoencoderStream = 7;

AutoencoderOptions AutoencoderFor(const evolution::TaskEnvironment& env, const std::string& kind) {
  AutoencoderOptions a;
  a.kind = kind;
  a.observation_shape = env.observation_space().shape;
  a.learning_rate = kind == "fc" ? 0.001 : 0.0005;
  return a;
}
}  // namespace

Json CtGraphEnvConfig(int depth) {
  // penna.md §4 / envs_config/ctgraph/graph_depth{2,3}.json: branching 2, fully aliased images
  // (both MDP flags off, one image per state type), crash −0.4, image seed 1.
  return Json{{"general_seed", 3},
              {"graph_shape", {{"depth", depth}, {"branching_factor", 2}, {"wait_prob", 0.0}}},
              {"reward",
               {{"high_reward_value", 1.0},
                {"crash_reward_value", -0.4},
                {"stochastic_sampling", false},
                {"reward_std", 0.1},
                {"reward_distribution", "needle_in_haystack"},
                {"min_static_reward_episodes", 0},
                {"max_static_reward_episodes", 0}}},
              {"observations",
               {{"MDP_decision_s", false},
                {"MDP_wait_s", false},
                {"wait_states", {2, 2}},
                {"decision_states", {3, 3}},
                {"graph_ends", {4, 4}}}},
              {"image_dataset",
               {{"seed", 1},
                {"nr_of_images", 5},
                {"noise_on_images_on_read", 0},
                {"small_rotation_on_read", 1}}},
              {"observation", "image"},
              {"goal", -1},
              {"end_on_arrival", false},
              {"max_episode_steps", 0}};
}

Json TMazeEnvConfig() {
  return Json{{"goal", 0},
              {"goal_reward", 1.0},
              {"crash_reward", -0.4},
              {"max_turns", 7},
              {"auto_forward", true},
              {"image_size", 32},
              {"field_of_view", 70.0},
              {"max_episode_steps", 0}};
}

PennaOptions CtGraphPreset(int depth, Json env_config) {
  PennaOptions o;
  o.env_name = "ctgraph";
  o.env_config = std::move(env_config);
  auto& e = o.evolution;
  e.ga.population = depth >= 3 ? 800 : 600;
  e.ga.num_inputs = 16;
  e.ga.standard_neurons = 3;
  e.ga.modulatory_neurons = 3;
  e.generations = 200;
  e.seed = 1001;
  e.schedule = {4, 100, 2, 1 << depth, evolution::SwitchRule::kCtGraph};
  e.evaluation.passes = 5;
  e.buffer_factor = 10;
  o.autoencoder = AutoencoderFor(*evolution::MakeTaskEnvironment("ctgraph", o.env_config), "fc");
  return o;
}

PennaOptions TMazePreset(Json env_config) {
  PennaOptions o;
  o.env_name = "tmaze";
  o.env_config = std::move(env_config);
  auto& e = o.evolution;
  e.ga.population = 800;
  e.ga.num_inputs = 8;
  e.ga.standard_neurons = 2;
  e.ga.modulatory_neurons = 2;
  e.generations = 400;
  e.seed = 1805;
  e.schedule = {8, 50, 3, 4, evolution::SwitchRule::kSegments};
  e.evaluation.passes = 3;
  e.buffer_factor = 1;
  o.autoencoder = AutoencoderFor(*evolution::MakeTaskEnvironment("tmaze", o.env_config), "conv");
  return o;
}

namespace {
// The autoencoder is small (batches of ≤ 32 rows); one intra-op thread keeps its arithmetic
// independent of the machine's core count and leaves the cores to the population.
int SingleThreadedTorch() {
  torch::set_num_threads(1);
  nn::SetBlasThreads(1);
  return 1;
}
}  // namespace

PennaRun::PennaRun(const PennaOptions& options, evolution::Communicator& comm)
    : options_(options),
      pool_((SingleThreadedTorch(), std::max(1, options.threads))),
      autoencoder_(options.autoencoder, DeriveSeed(options.evolution.seed, kAutoencoderStream)),
      evolution_(options.evolution, options.env_name, options.env_config, autoencoder_, pool_,
                 comm) {}

}  // namespace neuromod::systems::penna
