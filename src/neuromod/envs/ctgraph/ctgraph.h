// The Configurable Tree graph (CT-graph; Soltoggio, Ladosz, Ben-Iwhiwhu & Dick), a faithful
// re-implementation of the reference's `dev` branch (soltoggio/CT-graph f370c19,
// `gym_CTgraph/CTgraph_env.py`), which mask-lrl (thesis Ch. 5), the NM meta-RL work (Ch. 4) and
// PENN-A (Ch. 3) use. Spec: /work/shared/reference/ctgraph_and_masks.md §1,
// nm_metarl.md §5.2, penna.md §4.
//
// A tree of depth d and branching b: home → wait → decision point (DP) → b children (each a wait
// state followed by a DP) ... after the d-th decision one more wait state, then a leaf. Actions:
// 0 = wait/forward, 1..b = take branch a−1 at a DP; any other action in a wait or DP state
// crashes (crash reward, episode ends). Any action at home goes to the first wait state. Entering
// a leaf pays high_reward_value on the goal leaf (needle_in_haystack) or a depth-weighted match
// score (linear); the leaf's observation carries the reward cue (central 6×6 block, or the last
// 1D slot, set to high_value·r/high_r). The next action ends the episode (the reference resets
// internally and returns the home image), unless `end_on_arrival` ends it on arrival.
// Observations are dataset images (ctgraph_images.h) chosen per state by the reference's `X()`
// index map (§1.4): with either MDP flag set, home → 0, crash → 1, and other states map their
// base-b node code into their index range; states whose MDP flag is off draw a random image of
// their range each visit (with both flags off every state does). For b > 2 that map aliases
// some states of the shipped full-MDP configs (d2 b3: the third child's decision point shows the
// root's image); this is reproduced as is.
//
// Deliberate deviations (each documented in CTGraphSchema's help texts too):
//  - invalid depth (< 1), branching (< 2) and wait_prob (outside [0, 1)) are rejected with a
//    ConfigError; the reference silently clamps them to 1, 2 and 0;
//  - per-step randomness (wait_prob, the random image draws of non-MDP states, reward noise,
//    noise/rotation on read, automatic goal changes) comes from the instance's own Rng,
//    reseeded by Reset(seed); the reference uses numpy's global RNG and the image generator's
//    RandomState. Streams therefore differ when something is stochastic; every shipped config
//    is deterministic and identical. The default goal (goal = −1) is still the reference's first
//    draw `RandomState(general_seed).randint(0, b, d)`;
//  - the reward cue value is saturated to [0, 255] (numpy's float → uint8 cast of out-of-range
//    values is undefined);
//  - stepping after the episode ended throws UsageError (the reference keeps going).
#ifndef NEUROMOD_ENVS_CTGRAPH_CTGRAPH_H_
#define NEUROMOD_ENVS_CTGRAPH_CTGRAPH_H_

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/environment.h"
#include "neuromod/env/space.h"

namespace neuromod::envs::ctgraph {

// Defaults: the Ch. 5 CT8 config (mask-lrl `d3_imgseed1_pomdp_wait.json`).
struct CTGraphOptions {
  int64_t general_seed = 3;
  // graph_shape
  int depth = 3;
  int branching_factor = 2;
  double wait_prob = 0.0;
  // reward
  double high_reward_value = 1.0;
  double crash_reward_value = 0.0;
  bool stochastic_sampling = false;
  double reward_std = 0.1;
  std::string reward_distribution = "needle_in_haystack";
  int min_static_reward_episodes = 0;
  int max_static_reward_episodes = 0;
  // observations: inclusive [lo, hi] image-index ranges
  bool mdp_decision_states = true;
  bool mdp_wait_states = false;
  std::vector<int> wait_states = {2, 2};
  std::vector<int> decision_states = {3, 9};
  std::vector<int> graph_ends = {10, 17};
  // image_dataset
  int64_t image_seed = 1;
  int nr_of_images = 18;
  int noise_on_images_on_read = 0;
  int small_rotation_on_read = 1;
  // neuromod keys
  std::string observation = "image";  // "image" (12×12) or "onehot" (the reference's 1D mode)
  int64_t goal = -1;  // leaf index (path in base b, first decision most significant)
  bool end_on_arrival = false;
  int64_t max_episode_steps = 0;  // 0: no time limit
};

const Schema<CTGraphOptions>& CTGraphSchema();

enum class StateType : uint8_t { kHome = 0, kWait = 1, kDecision = 2, kEnd = 3, kCrash = 4 };
std::string_view StateTypeName(StateType type);

class CTGraph : public env::Environment {
 public:
  explicit CTGraph(const CTGraphOptions& options);

  std::string_view name() const override { return "ctgraph"; }
  const env::Space& observation_space() const override { return observation_space_; }
  const env::Space& action_space() const override { return action_space_; }
  std::optional<int64_t> max_episode_steps() const override;

  void Reset(uint64_t seed, std::span<std::byte> obs) override;
  void Reset(std::span<std::byte> obs) override;
  env::StepResult Step(const env::Action& action, std::span<std::byte> obs) override;

  std::string_view state_name() const override { return StateTypeName(state_); }
  nlohmann::json Describe() const override;
  std::vector<env::LabelledObservation> DistinctObservations() const override;
  nlohmann::json GetState() const override;
  void SetState(const nlohmann::json& state) override;

  // Task / oracle API.
  // Sets the rewarded leaf (0 .. num_leaves()−1); takes effect from the next leaf arrival.
  void SetGoal(int64_t leaf);
  int64_t goal() const { return goal_leaf_; }
  // The goal as branch indices, one per decision (the reference's high_reward_path).
  const std::vector<int>& GoalPath() const { return goal_path_; }
  int64_t num_leaves() const { return num_leaves_; }
  // The actions from Reset that reach `leaf` and end the episode (with wait_prob 0): the free
  // action at home, then 0 / branch+1 pairs, the 0 into the leaf, and the final action after it
  // (omitted with end_on_arrival).
  std::vector<int64_t> OptimalActions(int64_t leaf) const;
  // Probability that a uniform random policy reaches the goal: (1/(b+1))^(2d+1).
  double RandomSuccessProbability() const;

  // Introspection for tests and tools.
  StateType state_type() const { return state_; }
  int decisions_taken() const { return decisions_; }
  // The dataset image index the current state shows (the last one emitted).
  int current_image() const { return current_image_; }
  const CTGraphOptions& options() const { return options_; }
  // The whole dataset (nr_of_images observations of observation_space().bytes() each).
  std::span<const uint8_t> dataset() const { return *dataset_; }

 private:
  void CheckBuffer(std::span<std::byte> obs) const;
  void StartEpisode(std::span<std::byte> obs);
  int ImageIndex();
  int DrawFromRange(StateType type);
  // Writes the (noisy) observation of dataset image `index` into `out`.
  void Emit(int index, std::span<std::byte> obs);
  void AddRewardCue(double reward, std::span<std::byte> obs) const;
  double LeafReward();
  void ResetStaticReward();
  std::vector<int> LeafPath(int64_t leaf) const;

  CTGraphOptions options_;
  env::Space observation_space_;
  env::Space action_space_;
  int depth_;
  int branching_;
  int64_t num_leaves_;
  bool onehot_;
  bool mdp_any_;
  bool deterministic_reads_;
  bool linear_reward_;
  size_t obs_bytes_;
  double high_value_;
  // Index range [start, start + size) per state type (home, wait, decision, end, crash).
  std::array<int, 5> range_start_{};
  std::array<int, 5> range_size_{};
  std::shared_ptr<const std::vector<uint8_t>> dataset_;  // shared between instances
  std::vector<double> read_scratch_;                     // noisy image before rotation on read

  // Episode state.
  StateType state_ = StateType::kHome;
  int decisions_ = 0;
  int64_t node_code_ = 1;  // b^k + Σ path_i·b^(k−1−i): the reference's base-b node identifier
  std::vector<int> path_;
  int64_t steps_ = 0;
  bool episode_over_ = false;
  int current_image_ = 0;
  // Task state.
  int64_t goal_leaf_ = 0;
  int64_t goal_code_ = 0;  // node code of the goal leaf
  std::vector<int> goal_path_;
  int64_t episode_counter_ = 0;
  int64_t static_counter_ = 0;
  int64_t static_period_ = -1;
  Rng rng_;
};

}  // namespace neuromod::envs::ctgraph

#endif  // NEUROMOD_ENVS_CTGRAPH_CTGRAPH_H_
