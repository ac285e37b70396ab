// Minigrid's CrossingEnv (SimpleCrossing / LavaCrossing, S9 N1–N3) as a neuromod Environment.
//
// Thesis §5.5.2 and §5.9.4: the MG10 curriculum is two seeds (860, 861) of SimpleCrossingS9N1/N2/N3
// and LavaCrossingS9N1/N2, observed through Minigrid's 7×7×3 grid encoding, with the action space
// cut to left/right/forward, reward 1 − 0.9·steps/max_steps at the goal and 0 elsewhere, and lava
// ending the episode. The specification followed is Farama Minigrid v3.1.0
// (Farama-Foundation/Minigrid 9092872, `minigrid/envs/crossing.py`, `minigrid/minigrid_env.py`;
// the facts used are in docs/reference/minigrid.md §1):
//   - Layout (crossing.py `_gen_grid`): 9×9 walled room, agent at (1, 1) facing right, goal at
//     (7, 7); the six candidate rivers (vertical x = 2, 4, 6, then horizontal y = 2, 4, 6) are
//     shuffled and the first N kept; one gap per river along a shuffled staircase path, the gap
//     positions drawn with choice(range(a, b)). Random draws come from numpy's
//     Generator(PCG64(SeedSequence(seed))) re-implemented bit for bit (core/random/), so a seed
//     gives the layout of `gymnasium.make("MiniGrid-...-v0").reset(seed=seed)` (checked against a
//     Python port of `_gen_grid` running on numpy's real Generator, tools/golden/; the Minigrid
//     package itself was not available to run).
//   - Dynamics (minigrid_env.py `step`): actions left 0, right 1, forward 2, pickup 3, drop 4,
//     toggle 5, done 6 (3–6 do nothing here but use a step); walls block; stepping on lava
//     terminates with reward 0; reaching the goal terminates with 1 − 0.9·step_count/max_steps
//     (step_count including this step); truncated = step_count >= max_steps (default 4·9² = 324).
//   - Observation: the agent's view image, uint8 shape {7, 7, 3} indexed [x][y][channel], i.e.
//     flat index (x * 7 + y) * 3 + c (see grid.h). The direction and mission are not part of it
//     (Minigrid's ImgObsWrapper).
// Views are computed once per layout and (x, y, dir) and then copied, so a step costs a few
// dozen nanoseconds.
// Seeding: with fixed_layout_seed = -1 (Gymnasium), Reset(seed) reseeds and draws the layout, and
// Reset() draws a new layout from the continuing stream; a fresh instance behaves as if seeded
// with 0. With fixed_layout_seed >= 0, every reset rebuilds that seed's layout (a fixed task).
#ifndef NEUROMOD_ENVS_MINIGRID_CROSSING_H_
#define NEUROMOD_ENVS_MINIGRID_CROSSING_H_

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/core/random/numpy_generator.h"
#include "neuromod/env/environment.h"
#include "neuromod/envs/minigrid/grid.h"

namespace neuromod::minigrid {

// Minigrid's action indices.
enum class Action : int64_t {
  kLeft = 0,
  kRight = 1,
  kForward = 2,
  kPickup = 3,
  kDrop = 4,
  kToggle = 5,
  kDone = 6,
};

struct CrossingOptions {
  std::string name = "SimpleCrossingS9N1";
  int num_actions = 7;             // 7: Minigrid's full set; 3: left/right/forward (thesis)
  int64_t fixed_layout_seed = -1;  // -1: layout from the Reset seed (Gymnasium); >= 0: fixed
  int max_steps = 0;               // 0: 4 * size^2
};
const Schema<CrossingOptions>& CrossingSchema();

// The registered variants.
struct CrossingVariant {
  std::string_view name;  // e.g. "LavaCrossingS9N2"
  int size;
  int num_crossings;
  ObjectType obstacle;  // kWall or kLava
};
inline constexpr std::array<CrossingVariant, 6> kCrossingVariants = {{
    {"SimpleCrossingS9N1", 9, 1, ObjectType::kWall},
    {"SimpleCrossingS9N2", 9, 2, ObjectType::kWall},
    {"SimpleCrossingS9N3", 9, 3, ObjectType::kWall},
    {"LavaCrossingS9N1", 9, 1, ObjectType::kLava},
    {"LavaCrossingS9N2", 9, 2, ObjectType::kLava},
    {"LavaCrossingS9N3", 9, 3, ObjectType::kLava},
}};
// Throws ConfigError for an unknown name.
const CrossingVariant& FindCrossingVariant(std::string_view name);

// CrossingEnv._gen_grid into `grid` (size × size), drawing from `rng` in Minigrid's order.
// Allocates nothing.
void GenerateCrossingLayout(int num_crossings, ObjectType obstacle, NumpyGenerator& rng,
                            Grid& grid);

class CrossingEnv final : public env::Environment {
 public:
  explicit CrossingEnv(const CrossingOptions& options);

  std::string_view name() const override { return "minigrid"; }
  const env::Space& observation_space() const override { return observation_space_; }
  const env::Space& action_space() const override { return action_space_; }
  std::optional<int64_t> max_episode_steps() const override { return max_steps_; }

  void Reset(uint64_t seed, std::span<std::byte> obs) override;
  void Reset(std::span<std::byte> obs) override;
  env::StepResult Step(const env::Action& action, std::span<std::byte> obs) override;

  // The object under the agent: "empty", "goal" or "lava".
  std::string_view state_name() const override;
  nlohmann::json Describe() const override;
  // The full grid (label "full grid", width × height × 3 encoding [x][y][c] with the agent as
  // (10, 0, dir), as Minigrid's FullyObsWrapper) and the current agent view ("agent view").
  std::vector<env::LabelledObservation> DistinctObservations() const override;
  // Colour pictures of the full grid and of the agent's view.
  std::vector<env::RgbImage> RenderImages() const override;
  nlohmann::json GetState() const override;
  void SetState(const nlohmann::json& state) override;

  // The full grid as width × height × 3 bytes [x][y][c] (object, colour, state indices), with
  // the agent drawn as (10, 0, dir) if `with_agent`; for renderers.
  std::vector<uint8_t> EncodeFullGrid(bool with_agent) const;
  // The current observation (147 bytes), as the last Reset/Step wrote it.
  void EncodeObservation(std::span<uint8_t> out) const;

  // A shortest action sequence (left, right, forward) from the start to the goal of the current
  // grid, avoiding lava — optimal, as the goal reward falls with the step count. Describe()
  // lists it as `optimal_actions` for fixed layouts (used by the Fig. 5.8 analysis).
  std::vector<int64_t> OptimalActions() const;

  const CrossingVariant& variant() const { return variant_; }
  const Grid& grid() const { return grid_; }
  int agent_x() const { return agent_x_; }
  int agent_y() const { return agent_y_; }
  int agent_dir() const { return agent_dir_; }
  int step_count() const { return step_count_; }
  int max_steps() const { return max_steps_; }

 private:
  void StartEpisode(std::span<std::byte> obs);
  void WriteObservation(std::span<std::byte> obs);
  void InvalidateViewCache();

  CrossingOptions options_;
  const CrossingVariant& variant_;
  int max_steps_;
  env::Space observation_space_;
  env::Space action_space_;
  NumpyGenerator rng_;
  Grid grid_;
  int agent_x_ = 1;
  int agent_y_ = 1;
  int agent_dir_ = 0;
  int step_count_ = 0;
  // The view depends only on (x, y, dir) while the layout is unchanged, so views are computed
  // once per episode layout and then copied: view_cache_[((y * W + x) * 4 + dir) * 147 ...],
  // valid where view_cached_ is 1. Allocated at construction.
  std::vector<uint8_t> view_cache_;
  std::vector<uint8_t> view_cached_;
  bool cache_holds_fixed_layout_ = false;
};

}  // namespace neuromod::minigrid

#endif  // NEUROMOD_ENVS_MINIGRID_CROSSING_H_
