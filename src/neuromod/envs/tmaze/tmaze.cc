#include "neuromod/envs/tmaze/tmaze.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "neuromod/core/error.h"
#include "neuromod/env/registry.h"

namespace neuromod::envs::tmaze {
namespace {
using internal::Concat;

constexpr std::array<const char*, kRows> kGrid{"0101010", "0101010", "0111110",
                                               "0100010", "0100010", "0000000"};
constexpr std::array<int, 4> kDeltaRow{-1, 0, 1, 0};  // N, E, S, W
constexpr std::array<int, 4> kDeltaCol{0, 1, 0, -1};
constexpr std::array<uint8_t, 3> kSky{150, 190, 230};
constexpr std::array<uint8_t, 3> kFloor{70, 60, 50};
constexpr std::array<uint8_t, 3> kStone{140, 140, 140};
constexpr std::array<uint8_t, 3> kTeal{0, 150, 150};

int GoalAt(int row, int col) {
  for (int g = 0; g < kNumGoals; ++g) {
    if (kGoalCells[static_cast<size_t>(g)][0] == row &&
        kGoalCells[static_cast<size_t>(g)][1] == col) {
      return g;
    }
  }
  return -1;
}
}  // namespace

bool IsCorridor(int row, int col) {
  return row >= 0 && row < kRows && col >= 0 && col < kCols &&
         kGrid[static_cast<size_t>(row)][static_cast<size_t>(col)] == '1';
}

const Schema<TMazeOptions>& TMazeSchema() {
  static const auto* schema =
      &(new Schema<TMazeOptions>)
           ->Add("goal", &TMazeOptions::goal,
                 "rewarded maze end: 0 (4,1), 1 (4,5), 2 (0,1), 3 (0,5)", InRange<int64_t>(0, 3))
           .Add("goal_reward", &TMazeOptions::goal_reward, "reward at the goal end",
                InRange(-1e6, 1e6))
           .Add("crash_reward", &TMazeOptions::crash_reward,
                "reward for running into a wall or out of turns (reference -0.4)",
                InRange(-1e6, 1e6))
           .Add("max_turns", &TMazeOptions::max_turns,
                "turns allowed per episode, 0 = unlimited (reference 7)",
                InRange<int64_t>(0, 1000000))
           .Add("auto_forward", &TMazeOptions::auto_forward,
                "a turn is followed by a forward step (the reference's controller loop)")
           .Add("image_size", &TMazeOptions::image_size, "side of the square RGB view",
                InRange<int64_t>(8, 256))
           .Add("field_of_view", &TMazeOptions::field_of_view, "horizontal field of view, degrees",
                InRange(10.0, 170.0))
           .Add("max_episode_steps", &TMazeOptions::max_episode_steps, "time limit, 0 = none",
                InRange<int64_t>(0, 1000000000));
  return *schema;
}

TMaze::TMaze(const TMazeOptions& options)
    : options_(options),
      observation_space_(env::Space::Box({options.image_size, options.image_size, 3},
                                         env::DType::kUInt8, 0.0, 255.0)),
      action_space_(env::Space::Discrete(3)),
      view_bytes_(static_cast<size_t>(options.image_size * options.image_size * 3)),
      cell_index_(kRows * kCols, -1) {
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) {
      if (IsCorridor(r, c)) cell_index_[static_cast<size_t>(r * kCols + c)] = num_cells_++;
    }
  }
  views_.assign(view_bytes_ * static_cast<size_t>(kNumGoals * num_cells_ * 4 + 1), 0);
  for (int g = 0; g < kNumGoals; ++g) {
    for (int r = 0; r < kRows; ++r) {
      for (int c = 0; c < kCols; ++c) {
        if (!IsCorridor(r, c)) continue;
        for (int o = 0; o < 4; ++o) {
          const size_t id = static_cast<size_t>((g * num_cells_ + CellIndex(r, c)) * 4 + o);
          RenderView(r, c, o, g, std::span<uint8_t>(views_).subspan(id * view_bytes_, view_bytes_));
        }
      }
    }
  }
  SetGoal(options.goal);
}

std::optional<int64_t> TMaze::max_episode_steps() const {
  if (options_.max_episode_steps > 0) return options_.max_episode_steps;
  return std::nullopt;
}

int TMaze::CellIndex(int row, int col) const {
  return cell_index_[static_cast<size_t>(row * kCols + col)];
}

void TMaze::SetGoal(int64_t goal) {
  if (goal < 0 || goal >= kNumGoals) {
    throw UsageError(Concat("environment 'tmaze': goal ", goal, " is not a maze end (0..3)"));
  }
  goal_ = goal;
}

int TMaze::observation_id() const {
  if (crashed_) return num_observation_ids() - 1;
  return (static_cast<int>(goal_) * num_cells_ + CellIndex(row_, col_)) * 4 + orientation_;
}

std::span<const uint8_t> TMaze::view(int id) const {
  NEUROMOD_CHECK(id >= 0 && id < num_observation_ids(), "tmaze view ", id);
  return std::span<const uint8_t>(views_).subspan(static_cast<size_t>(id) * view_bytes_,
                                                  view_bytes_);
}

void TMaze::RenderView(int row, int col, int orientation, int64_t goal,
                       std::span<uint8_t> out) const {
  const int size = static_cast<int>(options_.image_size);
  NEUROMOD_CHECK(out.size() == view_bytes_, "view buffer");
  const double dir_x = kDeltaCol[static_cast<size_t>(orientation)];
  const double dir_y = kDeltaRow[static_cast<size_t>(orientation)];
  const double half = std::tan(options_.field_of_view * 3.14159265358979323846 / 360.0);
  // The camera plane points to the right of the view direction.
  const double plane_x = -dir_y * half, plane_y = dir_x * half;
  const double pos_x = col + 0.5, pos_y = row + 0.5;
  const auto [goal_row, goal_col] = kGoalCells[static_cast<size_t>(goal)];
  for (int x = 0; x < size; ++x) {
    const double camera = 2.0 * (x + 0.5) / size - 1.0;
    const double ray_x = dir_x + plane_x * camera, ray_y = dir_y + plane_y * camera;
    int map_x = col, map_y = row;
    const double delta_x = ray_x == 0.0 ? 1e30 : std::abs(1.0 / ray_x);
    const double delta_y = ray_y == 0.0 ? 1e30 : std::abs(1.0 / ray_y);
    const int step_x = ray_x < 0 ? -1 : 1, step_y = ray_y < 0 ? -1 : 1;
    double side_x = ray_x < 0 ? (pos_x - map_x) * delta_x : (map_x + 1.0 - pos_x) * delta_x;
    double side_y = ray_y < 0 ? (pos_y - map_y) * delta_y : (map_y + 1.0 - pos_y) * delta_y;
    bool east_west = false;
    int from_x = map_x, from_y = map_y;
    for (int guard = 0; guard < 64; ++guard) {
      from_x = map_x;
      from_y = map_y;
      if (side_x < side_y) {
        side_x += delta_x;
        map_x += step_x;
        east_west = true;
      } else {
        side_y += delta_y;
        map_y += step_y;
        east_west = false;
      }
      if (!IsCorridor(map_y, map_x)) break;
    }
    const double distance = std::max(east_west ? side_x - delta_x : side_y - delta_y, 1e-3);
    const bool teal = from_y == goal_row && from_x == goal_col;
    std::array<uint8_t, 3> wall = teal ? kTeal : kStone;
    const double shade = (east_west ? 0.75 : 1.0) * std::max(0.35, 1.0 - distance / 8.0);
    for (auto& channel : wall) channel = static_cast<uint8_t>(std::lround(channel * shade));
    const double height = size / distance;
    const double top = size / 2.0 - height / 2.0, bottom = size / 2.0 + height / 2.0;
    for (int y = 0; y < size; ++y) {
      const double centre = y + 0.5;
      const auto& colour = centre < top ? kSky : (centre >= bottom ? kFloor : wall);
      std::memcpy(out.data() + (static_cast<size_t>(y) * size + x) * 3, colour.data(), 3);
    }
  }
}

void TMaze::Emit(std::span<std::byte> obs) const {
  if (obs.size() != view_bytes_) {
    throw UsageError(Concat("environment 'tmaze': observation buffer has ", obs.size(),
                            " bytes; expected ", view_bytes_));
  }
  const auto v = view(observation_id());
  std::memcpy(obs.data(), v.data(), v.size());
}

void TMaze::Reset(uint64_t seed, std::span<std::byte> obs) {
  (void)seed;  // deterministic
  Reset(obs);
}

void TMaze::Reset(std::span<std::byte> obs) {
  row_ = kStartCell[0];
  col_ = kStartCell[1];
  orientation_ = kSouth;
  turns_ = 0;
  steps_ = 0;
  crashed_ = false;
  episode_over_ = false;
  state_ = "start";
  Emit(obs);
}

env::StepResult TMaze::Forward() {
  env::StepResult r;
  const int next_row = row_ + kDeltaRow[static_cast<size_t>(orientation_)];
  const int next_col = col_ + kDeltaCol[static_cast<size_t>(orientation_)];
  if (!IsCorridor(next_row, next_col)) {
    crashed_ = true;
    state_ = "crash";
    r.reward = options_.crash_reward;
    r.terminated = true;
    return r;
  }
  row_ = next_row;
  col_ = next_col;
  const int end = GoalAt(row_, col_);
  if (end >= 0) {
    r.terminated = true;
    r.reward = end == goal_ ? options_.goal_reward : 0.0;
    state_ = end == goal_ ? "goal" : "end";
    return r;
  }
  int exits = 0;
  for (int o = 0; o < 4; ++o) {
    exits += IsCorridor(row_ + kDeltaRow[static_cast<size_t>(o)],
                        col_ + kDeltaCol[static_cast<size_t>(o)]);
  }
  state_ = exits >= 3 ? "junction" : "corridor";
  return r;
}

env::StepResult TMaze::Step(const env::Action& action, std::span<std::byte> obs) {
  if (episode_over_) {
    throw UsageError("environment 'tmaze': the episode has ended; call Reset first");
  }
  ValidateAction(action);
  env::StepResult r;
  bool move = true;
  if (action.index != 0) {
    if (options_.max_turns > 0 && turns_ >= options_.max_turns) {
      r.reward = options_.crash_reward;
      r.terminated = true;
      state_ = "out of turns";
      move = false;
    } else {
      orientation_ = (orientation_ + (action.index == 1 ? 3 : 1)) % 4;
      ++turns_;
      move = options_.auto_forward;
      if (!move) state_ = "turned";
    }
  }
  if (move) r = Forward();
  ++steps_;
  if (!r.terminated && options_.max_episode_steps > 0 && steps_ >= options_.max_episode_steps) {
    r.truncated = true;
  }
  episode_over_ = r.done();
  Emit(obs);
  return r;
}

std::string_view TMaze::state_name() const { return state_; }

nlohmann::json TMaze::Describe() const {
  return {{"goal", goal_},
          {"goal_cell",
           {kGoalCells[static_cast<size_t>(goal_)][0], kGoalCells[static_cast<size_t>(goal_)][1]}},
          {"start", {kStartCell[0], kStartCell[1]}},
          {"actions", {"forward", "turn left", "turn right"}},
          {"distinct_observations", num_observation_ids()}};
}

std::vector<env::LabelledObservation> TMaze::DistinctObservations() const {
  std::vector<env::LabelledObservation> result;
  static constexpr std::array<const char*, 4> kNames{"N", "E", "S", "W"};
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) {
      if (!IsCorridor(r, c)) continue;
      for (int o = 0; o < 4; ++o) {
        env::LabelledObservation obs;
        obs.label = Concat("(", r, ",", c, ")", kNames[static_cast<size_t>(o)], " goal ", goal_);
        const auto v = view((static_cast<int>(goal_) * num_cells_ + CellIndex(r, c)) * 4 + o);
        obs.pixels.assign(v.begin(), v.end());
        result.push_back(std::move(obs));
      }
    }
  }
  return result;
}

std::vector<env::RgbImage> TMaze::RenderImages() const {
  std::vector<env::RgbImage> images;
  // Bird's-eye map: corridors light, walls dark, the goal end teal, the start orange.
  constexpr int kScale = 8;
  env::RgbImage map{Concat("map, goal ", goal_), kCols * kScale, kRows * kScale, {}};
  map.rgb.resize(static_cast<size_t>(map.width * map.height * 3));
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      const int r = y / kScale, c = x / kScale;
      std::array<uint8_t, 3> colour = IsCorridor(r, c) ? std::array<uint8_t, 3>{220, 220, 220}
                                                       : std::array<uint8_t, 3>{40, 40, 40};
      if (GoalAt(r, c) == goal_) colour = kTeal;
      if (r == kStartCell[0] && c == kStartCell[1]) colour = {230, 140, 30};
      std::memcpy(map.rgb.data() + static_cast<size_t>((y * map.width + x) * 3), colour.data(), 3);
    }
  }
  images.push_back(std::move(map));
  // The views along the path to the goal end.
  static constexpr std::array<const char*, 4> kNames{"N", "E", "S", "W"};
  const int size = static_cast<int>(options_.image_size);
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) {
      if (!IsCorridor(r, c)) continue;
      for (int o = 0; o < 4; ++o) {
        // Only the orientations along a corridor (the views an agent can have).
        if (!IsCorridor(r - kDeltaRow[static_cast<size_t>(o)],
                        c - kDeltaCol[static_cast<size_t>(o)]) &&
            !(r == kStartCell[0] && c == kStartCell[1] && o == kSouth)) {
          continue;
        }
        env::RgbImage img{
            Concat("(", r, ",", c, ")", kNames[static_cast<size_t>(o)]), size, size, {}};
        const auto v = view((static_cast<int>(goal_) * num_cells_ + CellIndex(r, c)) * 4 + o);
        img.rgb.assign(v.begin(), v.end());
        images.push_back(std::move(img));
      }
    }
  }
  return images;
}

nlohmann::json TMaze::GetState() const {
  return {
      {"goal", goal_},   {"row", row_},     {"col", col_},         {"orientation", orientation_},
      {"turns", turns_}, {"steps", steps_}, {"crashed", crashed_}, {"episode_over", episode_over_},
      {"state", state_}};
}

void TMaze::SetState(const nlohmann::json& state) {
  try {
    const auto row = state.at("row").get<int>();
    const auto col = state.at("col").get<int>();
    const auto orientation = state.at("orientation").get<int>();
    const bool crashed = state.at("crashed").get<bool>();
    if ((!crashed && !IsCorridor(row, col)) || orientation < 0 || orientation > 3) {
      throw UsageError("inconsistent position");
    }
    SetGoal(state.at("goal").get<int64_t>());
    row_ = row;
    col_ = col;
    orientation_ = orientation;
    crashed_ = crashed;
    turns_ = state.at("turns").get<int64_t>();
    steps_ = state.at("steps").get<int64_t>();
    episode_over_ = state.at("episode_over").get<bool>();
    state_ = state.at("state").get<std::string>();
  } catch (const std::exception& e) {
    throw UsageError(Concat("environment 'tmaze': invalid state: ", e.what()));
  }
}

namespace {
env::EnvironmentType MakeTMazeType() {
  auto type = env::MakeEnvironmentType<TMazeOptions, TMaze>(
      "tmaze",
      "first-person double T-maze, 32x32 RGB ray-cast views, 4 maze ends (thesis Ch. 3 Malmo "
      "stand-in)",
      "discrete", TMazeSchema(), {{"--goal", "goal", "rewarded maze end 0..3"}});
  type.shipped_configs = {"penna.yaml"};
  return type;
}
}  // namespace

NEUROMOD_REGISTER_ENVIRONMENT(MakeTMazeType());

}  // namespace neuromod::envs::tmaze
