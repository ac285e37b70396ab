// A first-person double T-maze rendered as 32×32 RGB by a small ray-caster: the stand-in for
// the thesis's Malmo Minecraft double T-maze (§3.3.2, Fig. 3.2C), which cannot run here. The
// geometry, start, goals, rewards and turn rule are the reference's grid replica of that maze
// (dlpbc/penn-a 1f11e03, `mcaltenv/minecraft_maze_alt.py`); the pictures are our own (the
// reference ships Minecraft screenshots per cell, orientation and goal).
//
// Grid (row, column), 1 = corridor:          Start (0, 3) facing south. A stem leads to the
//   0 1 0 1 0 1 0                              first junction (2, 3); the cross corridor to the
//   0 1 0 1 0 1 0                              two second-level junctions (2, 1) and (2, 5); each
//   0 1 1 1 1 1 0                              has an arm north and south ending in a maze end:
//   0 1 0 0 0 1 0                              goal 0 = (4, 1), 1 = (4, 5), 2 = (0, 1),
//   0 1 0 0 0 1 0                              3 = (0, 5) (the reference's goal order).
//   0 0 0 0 0 0 0
// Actions: 0 = forward, 1 = turn left, 2 = turn right. A turn is followed by an automatic
// forward step (the reference's controller loop does this; `auto_forward: false` turns in
// place). Moving into a wall (or off the grid) crashes: crash_reward (−0.4), episode ends, black
// observation. Entering any maze end ends the episode with goal_reward on the goal end, 0 on the
// others. More than max_turns turns ends the episode with crash_reward (the reference's
// max_num_turns = 7; unreachable without crashing first in this maze).
// The walls around the goal end are teal; other walls are grey stone, darker on east/west
// faces and fading with distance, under a light sky and above a dark floor.
#ifndef NEUROMOD_ENVS_TMAZE_TMAZE_H_
#define NEUROMOD_ENVS_TMAZE_TMAZE_H_

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/env/environment.h"

namespace neuromod::envs::tmaze {

struct TMazeOptions {
  int64_t goal = 0;  // maze end 0..3
  double goal_reward = 1.0;
  double crash_reward = -0.4;
  int64_t max_turns = 7;  // 0: unlimited
  bool auto_forward = true;
  int64_t image_size = 32;
  double field_of_view = 70.0;    // degrees
  int64_t max_episode_steps = 0;  // 0: no time limit
};

const Schema<TMazeOptions>& TMazeSchema();

enum Orientation : int { kNorth = 0, kEast = 1, kSouth = 2, kWest = 3 };
inline constexpr int kRows = 6;
inline constexpr int kCols = 7;
inline constexpr int kNumGoals = 4;
inline constexpr std::array<std::array<int, 2>, kNumGoals> kGoalCells{
    {{4, 1}, {4, 5}, {0, 1}, {0, 5}}};
inline constexpr std::array<int, 2> kStartCell{0, 3};

bool IsCorridor(int row, int col);

class TMaze : public env::Environment {
 public:
  explicit TMaze(const TMazeOptions& options);

  std::string_view name() const override { return "tmaze"; }
  const env::Space& observation_space() const override { return observation_space_; }
  const env::Space& action_space() const override { return action_space_; }
  std::optional<int64_t> max_episode_steps() const override;

  void Reset(uint64_t seed, std::span<std::byte> obs) override;
  void Reset(std::span<std::byte> obs) override;
  env::StepResult Step(const env::Action& action, std::span<std::byte> obs) override;
  std::string_view state_name() const override;
  nlohmann::json Describe() const override;
  std::vector<env::LabelledObservation> DistinctObservations() const override;
  std::vector<env::RgbImage> RenderImages() const override;
  nlohmann::json GetState() const override;
  void SetState(const nlohmann::json& state) override;

  void SetGoal(int64_t goal);
  int64_t goal() const { return goal_; }
  int row() const { return row_; }
  int col() const { return col_; }
  int orientation() const { return orientation_; }
  bool crashed() const { return crashed_; }

  // Distinct observations: one per (goal, corridor cell, orientation) and the crash screen.
  int num_observation_ids() const { return static_cast<int>(views_.size() / view_bytes_); }
  int observation_id() const;
  std::span<const uint8_t> view(int id) const;
  // Renders the first-person view from a corridor cell (HWC RGB) with `goal` teal.
  void RenderView(int row, int col, int orientation, int64_t goal, std::span<uint8_t> out) const;

 private:
  int CellIndex(int row, int col) const;
  void Emit(std::span<std::byte> obs) const;
  env::StepResult Forward();

  TMazeOptions options_;
  env::Space observation_space_;
  env::Space action_space_;
  size_t view_bytes_;
  std::vector<int> cell_index_;  // kRows × kCols → corridor index or −1
  int num_cells_ = 0;
  std::vector<uint8_t> views_;  // all distinct observations, then the crash screen
  int64_t goal_ = 0;
  int row_ = 0, col_ = 0, orientation_ = kSouth;
  int64_t turns_ = 0, steps_ = 0;
  bool crashed_ = false, episode_over_ = true;
  std::string state_;
};

}  // namespace neuromod::envs::tmaze

#endif  // NEUROMOD_ENVS_TMAZE_TMAZE_H_
