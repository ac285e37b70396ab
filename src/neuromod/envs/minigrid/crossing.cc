#include "neuromod/envs/minigrid/crossing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "neuromod/core/error.h"
#include "neuromod/env/registry.h"

namespace neuromod::minigrid {
namespace {

constexpr int kAgentStartX = 1;
constexpr int kAgentStartY = 1;
constexpr int kAgentStartDir = 0;

std::vector<std::string> VariantNames() {
  std::vector<std::string> names;
  for (const auto& v : kCrossingVariants) names.emplace_back(v.name);
  return names;
}

std::string Hex128(__uint128_t v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%016llx%016llx", static_cast<unsigned long long>(v >> 64),
                static_cast<unsigned long long>(v));
  return buf;
}

__uint128_t ParseHex128(const std::string& s) {
  if (s.empty() || s.size() > 32) throw RuntimeFailure("minigrid state: bad 128-bit value " + s);
  __uint128_t v = 0;
  for (char c : s) {
    int d = 0;
    if (c >= '0' && c <= '9')
      d = c - '0';
    else if (c >= 'a' && c <= 'f')
      d = c - 'a' + 10;
    else
      throw RuntimeFailure("minigrid state: bad 128-bit value " + s);
    v = (v << 4) | static_cast<__uint128_t>(d);
  }
  return v;
}

}  // namespace

const Schema<CrossingOptions>& CrossingSchema() {
  static const auto* schema =
      &(new Schema<CrossingOptions>)
           ->Add("name", &CrossingOptions::name,
                 "Minigrid variant: SimpleCrossingS9N1|N2|N3 (walls) or LavaCrossingS9N1|N2|N3",
                 OneOf(VariantNames()))
           .Add("num_actions", &CrossingOptions::num_actions,
                "7 = Minigrid's full action set; 3 = left/right/forward only (as in the thesis)",
                Check<int>([](const int& n) -> std::optional<std::string> {
                  if (n == 3 || n == 7) return std::nullopt;
                  return std::string("3 or 7");
                }))
           .Add("fixed_layout_seed", &CrossingOptions::fixed_layout_seed,
                "-1: the layout comes from the Reset seed and later resets continue the stream "
                "(Gymnasium); >= 0: every reset rebuilds this seed's layout (a fixed task)",
                AtLeast<int64_t>(-1))
           .Add("max_steps", &CrossingOptions::max_steps,
                "episode time limit; 0 = Minigrid's 4 * size^2 (324 for S9)", AtLeast(0));
  return *schema;
}

const CrossingVariant& FindCrossingVariant(std::string_view name) {
  for (const auto& v : kCrossingVariants) {
    if (v.name == name) return v;
  }
  std::string list;
  for (const auto& v : kCrossingVariants) list += (list.empty() ? "" : ", ") + std::string(v.name);
  throw ConfigError(
      internal::Concat("minigrid: unknown variant '", name, "'; expected one of ", list));
}

void GenerateCrossingLayout(int num_crossings, ObjectType obstacle, NumpyGenerator& rng,
                            Grid& grid) {
  const int width = grid.width();
  const int height = grid.height();
  NEUROMOD_CHECK(width == height && width % 2 == 1 && width >= 5 && width <= 65,
                 "crossing grid must be square and odd, got ", width, "x", height);
  const Cell obstacle_cell = obstacle == ObjectType::kLava ? Cell::Lava() : Cell::Wall();

  grid.Fill(Cell::Empty());
  grid.WallRect(0, 0, width, height);
  grid.Set(width - 2, height - 2, Cell::Goal());

  // Candidate rivers: vertical at x = 2, 4, ..., then horizontal at y = 2, 4, ...
  struct River {
    bool vertical;
    int pos;
  };
  std::array<River, 64> rivers{};
  size_t num_rivers = 0;
  for (int i = 2; i < height - 2; i += 2) rivers[num_rivers++] = {true, i};
  for (int j = 2; j < width - 2; j += 2) rivers[num_rivers++] = {false, j};
  NEUROMOD_CHECK(num_crossings >= 0 && static_cast<size_t>(num_crossings) <= num_rivers,
                 "num_crossings ", num_crossings, " > ", num_rivers, " candidate rivers");
  rng.Shuffle(std::span<River>(rivers.data(), num_rivers));

  // limits_v = [0] + sorted vertical positions + [H-1]; limits_h likewise.
  std::array<int, 66> limits_v{};
  std::array<int, 66> limits_h{};
  size_t nv = 0;
  size_t nh = 0;
  for (int k = 0; k < num_crossings; ++k) {
    const River& r = rivers[static_cast<size_t>(k)];
    if (r.vertical)
      limits_v[1 + nv++] = r.pos;
    else
      limits_h[1 + nh++] = r.pos;
  }
  std::sort(limits_v.begin() + 1, limits_v.begin() + 1 + static_cast<std::ptrdiff_t>(nv));
  std::sort(limits_h.begin() + 1, limits_h.begin() + 1 + static_cast<std::ptrdiff_t>(nh));
  limits_v[0] = 0;
  limits_v[nv + 1] = height - 1;
  limits_h[0] = 0;
  limits_h[nh + 1] = width - 1;

  // Obstacles: the horizontal rivers, then the vertical ones (intersections written twice).
  for (size_t k = 1; k <= nh; ++k) {
    for (int x = 1; x < width - 1; ++x) grid.Set(x, limits_h[k], obstacle_cell);
  }
  for (size_t k = 1; k <= nv; ++k) {
    for (int y = 1; y < height - 1; ++y) grid.Set(limits_v[k], y, obstacle_cell);
  }

  // path = [h] * len(rivers_v) + [v] * len(rivers_h), shuffled; h = cross a vertical river.
  std::array<bool, 64> path_is_h{};
  const size_t path_len = nv + nh;
  for (size_t k = 0; k < path_len; ++k) path_is_h[k] = k < nv;
  rng.Shuffle(std::span<bool>(path_is_h.data(), path_len));

  size_t room_i = 0;
  size_t room_j = 0;
  for (size_t k = 0; k < path_len; ++k) {
    int i = 0;
    int j = 0;
    if (path_is_h[k]) {
      i = limits_v[room_i + 1];
      j = static_cast<int>(rng.ChoiceRange(limits_h[room_j] + 1, limits_h[room_j + 1]));
      ++room_i;
    } else {
      i = static_cast<int>(rng.ChoiceRange(limits_v[room_i] + 1, limits_v[room_i + 1]));
      j = limits_h[room_j + 1];
      ++room_j;
    }
    grid.Set(i, j, Cell::Empty());
  }
}

CrossingEnv::CrossingEnv(const CrossingOptions& options)
    : options_(options),
      variant_(FindCrossingVariant(options.name)),
      max_steps_(options.max_steps > 0 ? options.max_steps : 4 * variant_.size * variant_.size),
      observation_space_(env::Space::Box({kViewSize, kViewSize, 3}, env::DType::kUInt8, 0, 255)),
      action_space_(env::Space::Discrete(options.num_actions)),
      rng_(0),
      grid_(variant_.size, variant_.size),
      view_cache_(static_cast<size_t>(variant_.size * variant_.size * 4 * kViewEncodingSize)),
      view_cached_(static_cast<size_t>(variant_.size * variant_.size * 4), 0) {
  if (options.num_actions != 3 && options.num_actions != 7) {
    throw ConfigError(internal::Concat("config key 'num_actions': value ", options.num_actions,
                                       " is not allowed; expected 3 or 7"));
  }
  if (options.fixed_layout_seed < -1) {
    throw ConfigError(internal::Concat("config key 'fixed_layout_seed': value ",
                                       options.fixed_layout_seed,
                                       " is not allowed; expected a value >= -1"));
  }
  // A fresh instance shows the layout Reset(0) (or the fixed seed) would build, without touching
  // rng_, so that a first Reset() equals Reset(0).
  NumpyGenerator preview(
      options.fixed_layout_seed >= 0 ? static_cast<uint64_t>(options.fixed_layout_seed) : 0);
  GenerateCrossingLayout(variant_.num_crossings, variant_.obstacle, preview, grid_);
}

void CrossingEnv::Reset(uint64_t seed, std::span<std::byte> obs) {
  rng_ = NumpyGenerator(seed);
  StartEpisode(obs);
}

void CrossingEnv::Reset(std::span<std::byte> obs) { StartEpisode(obs); }

void CrossingEnv::InvalidateViewCache() {
  std::fill(view_cached_.begin(), view_cached_.end(), uint8_t{0});
  cache_holds_fixed_layout_ = false;
}

void CrossingEnv::StartEpisode(std::span<std::byte> obs) {
  if (options_.fixed_layout_seed >= 0) {
    // Rebuilding the fixed seed's layout gives the same grid every time, so the views computed
    // for it stay valid across resets.
    NumpyGenerator layout_rng(static_cast<uint64_t>(options_.fixed_layout_seed));
    GenerateCrossingLayout(variant_.num_crossings, variant_.obstacle, layout_rng, grid_);
    if (!cache_holds_fixed_layout_) {
      InvalidateViewCache();
      cache_holds_fixed_layout_ = true;
    }
  } else {
    GenerateCrossingLayout(variant_.num_crossings, variant_.obstacle, rng_, grid_);
    InvalidateViewCache();
  }
  agent_x_ = kAgentStartX;
  agent_y_ = kAgentStartY;
  agent_dir_ = kAgentStartDir;
  step_count_ = 0;
  WriteObservation(obs);
}

env::StepResult CrossingEnv::Step(const env::Action& action, std::span<std::byte> obs) {
  if (action.index < 0 || action.index >= options_.num_actions) ValidateAction(action);
  env::StepResult result;
  ++step_count_;
  const auto [dx, dy] = kDirToVec[static_cast<size_t>(agent_dir_)];
  const int fwd_x = agent_x_ + dx;
  const int fwd_y = agent_y_ + dy;
  switch (static_cast<Action>(action.index)) {
    case Action::kLeft:
      agent_dir_ = (agent_dir_ + 3) % 4;
      break;
    case Action::kRight:
      agent_dir_ = (agent_dir_ + 1) % 4;
      break;
    case Action::kForward: {
      const Cell& front = grid_.Get(fwd_x, fwd_y);
      if (front.CanEnter()) {
        agent_x_ = fwd_x;
        agent_y_ = fwd_y;
      }
      if (front.type == ObjectType::kGoal) {
        result.terminated = true;
        result.reward = 1.0 - 0.9 * (static_cast<double>(step_count_) / max_steps_);
      } else if (front.type == ObjectType::kLava) {
        result.terminated = true;
      }
      break;
    }
    default:  // pickup, drop, toggle, done: nothing to pick up, carry, toggle or finish here
      break;
  }
  result.truncated = step_count_ >= max_steps_;
  WriteObservation(obs);
  return result;
}

void CrossingEnv::WriteObservation(std::span<std::byte> obs) {
  NEUROMOD_CHECK(obs.size() == static_cast<size_t>(kViewEncodingSize), "minigrid: observation ",
                 "buffer has ", obs.size(), " bytes; expected ", kViewEncodingSize);
  const size_t slot = static_cast<size_t>((agent_y_ * grid_.width() + agent_x_) * 4 + agent_dir_);
  uint8_t* cached = view_cache_.data() + slot * kViewEncodingSize;
  if (!view_cached_[slot]) {
    grid_.EncodeAgentView(agent_x_, agent_y_, agent_dir_, {cached, kViewEncodingSize});
    view_cached_[slot] = 1;
  }
  std::memcpy(obs.data(), cached, kViewEncodingSize);
}

void CrossingEnv::EncodeObservation(std::span<uint8_t> out) const {
  grid_.EncodeAgentView(agent_x_, agent_y_, agent_dir_, out);
}

std::string_view CrossingEnv::state_name() const {
  switch (grid_.Get(agent_x_, agent_y_).type) {
    case ObjectType::kGoal:
      return "goal";
    case ObjectType::kLava:
      return "lava";
    default:
      return "empty";
  }
}

std::vector<uint8_t> CrossingEnv::EncodeFullGrid(bool with_agent) const {
  std::vector<uint8_t> out(static_cast<size_t>(grid_.width() * grid_.height() * 3));
  grid_.Encode(out);
  if (with_agent) {
    uint8_t* a = out.data() + (agent_x_ * grid_.height() + agent_y_) * 3;
    a[0] = static_cast<uint8_t>(ObjectType::kAgent);
    a[1] = static_cast<uint8_t>(Color::kRed);
    a[2] = static_cast<uint8_t>(agent_dir_);
  }
  return out;
}

std::vector<int64_t> CrossingEnv::OptimalActions() const {
  // Breadth-first search over (x, y, direction); every action costs one step.
  const int w = grid_.width(), h = grid_.height();
  auto index = [&](int x, int y, int d) { return (y * w + x) * 4 + d; };
  std::vector<int> parent(static_cast<size_t>(w * h * 4), -2);  // -2: unvisited
  std::vector<int64_t> via(parent.size(), -1);
  std::vector<int> queue{index(kAgentStartX, kAgentStartY, kAgentStartDir)};
  parent[static_cast<size_t>(queue.front())] = -1;
  int goal_state = -1;
  for (size_t head = 0; head < queue.size() && goal_state < 0; ++head) {
    const int s = queue[head];
    const int d = s % 4, x = (s / 4) % w, y = s / 4 / w;
    const auto [dx, dy] = kDirToVec[static_cast<size_t>(d)];
    const Cell front = grid_.GetOrWall(x + dx, y + dy);
    const bool can_advance = front.CanEnter() && front.type != ObjectType::kLava;
    const std::array<std::pair<int64_t, int>, 3> moves = {{
        {static_cast<int64_t>(Action::kLeft), index(x, y, (d + 3) % 4)},
        {static_cast<int64_t>(Action::kRight), index(x, y, (d + 1) % 4)},
        {static_cast<int64_t>(Action::kForward), index(x + dx, y + dy, d)},
    }};
    for (const auto& [action, next] : moves) {
      const bool forward = action == static_cast<int64_t>(Action::kForward);
      if (forward && !can_advance) continue;
      if (parent[static_cast<size_t>(next)] != -2) continue;
      parent[static_cast<size_t>(next)] = s;
      via[static_cast<size_t>(next)] = action;
      if (forward && front.type == ObjectType::kGoal) {
        goal_state = next;
        break;
      }
      queue.push_back(next);
    }
  }
  std::vector<int64_t> actions;
  for (int s = goal_state; s >= 0 && parent[static_cast<size_t>(s)] != -1;
       s = parent[static_cast<size_t>(s)]) {
    actions.push_back(via[static_cast<size_t>(s)]);
  }
  std::reverse(actions.begin(), actions.end());
  return actions;  // empty if the goal is unreachable
}

nlohmann::json CrossingEnv::Describe() const {
  nlohmann::json j;
  j["variant"] = std::string(variant_.name);
  j["gym_id"] = "MiniGrid-" + std::string(variant_.name) + "-v0";
  j["size"] = variant_.size;
  j["num_crossings"] = variant_.num_crossings;
  j["obstacle"] = std::string(ObjectName(variant_.obstacle));
  j["agent_start"] = {kAgentStartX, kAgentStartY};
  j["agent_start_dir"] = kAgentStartDir;
  j["goal"] = {variant_.size - 2, variant_.size - 2};
  j["layout"] = grid_.ToStrings();
  j["layout_legend"] =
      "row y top to bottom, column x left to right; # wall, L lava, G goal, . empty";
  j["max_steps"] = max_steps_;
  j["num_actions"] = options_.num_actions;
  j["fixed_layout_seed"] = options_.fixed_layout_seed;
  if (options_.fixed_layout_seed >= 0) j["optimal_actions"] = OptimalActions();
  j["mission"] = variant_.obstacle == ObjectType::kLava
                     ? "avoid the lava and get to the green goal square"
                     : "find the opening and get to the green goal square";
  j["observation_order"] = "[x][y][channel]: index (x*7+y)*3+c, channels object, colour, state";
  return j;
}

std::vector<env::LabelledObservation> CrossingEnv::DistinctObservations() const {
  std::vector<env::LabelledObservation> out(2);
  out[0].label = "full grid";
  out[0].pixels = EncodeFullGrid(true);
  out[1].label = "agent view";
  out[1].pixels.resize(kViewEncodingSize);
  EncodeObservation(out[1].pixels);
  return out;
}

namespace {

constexpr int kTile = 16;

std::array<uint8_t, 3> TileColour(uint8_t object, uint8_t colour) {
  static constexpr uint8_t kPalette[kNumColors][3] = {
      {255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {112, 39, 195}, {255, 255, 0}, {100, 100, 100}};
  switch (static_cast<ObjectType>(object)) {
    case ObjectType::kUnseen:
      return {0, 0, 0};
    case ObjectType::kEmpty:
      return {40, 40, 40};
    case ObjectType::kLava:
      return {255, 128, 0};  // Minigrid draws lava orange
    default:
      if (colour < kNumColors)
        return {kPalette[colour][0], kPalette[colour][1], kPalette[colour][2]};
      return {255, 255, 255};
  }
}

// Draws a [x][y][3] encoding as tiles; the agent (object 10, state = dir) as a red triangle.
env::RgbImage DrawEncoding(const std::string& label, const uint8_t* enc, int w, int h, int agent_x,
                           int agent_y, int agent_dir) {
  env::RgbImage img;
  img.label = label;
  img.width = w * kTile;
  img.height = h * kTile;
  img.rgb.assign(static_cast<size_t>(img.width * img.height * 3), 0);
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) {
      const uint8_t* e = enc + (x * h + y) * 3;
      const bool is_agent =
          static_cast<ObjectType>(e[0]) == ObjectType::kAgent || (x == agent_x && y == agent_y);
      const auto base = TileColour(is_agent ? 1 : e[0], e[1]);
      const int dir = static_cast<ObjectType>(e[0]) == ObjectType::kAgent ? e[2] : agent_dir;
      for (int py = 0; py < kTile; ++py) {
        for (int px = 0; px < kTile; ++px) {
          std::array<uint8_t, 3> c = base;
          if (px == 0 || py == 0) c = {0, 0, 0};  // grid lines
          if (is_agent) {
            // Triangle pointing along dir: distance along the facing axis bounds the width.
            const double u = (px + 0.5) / kTile - 0.5;
            const double v = (py + 0.5) / kTile - 0.5;
            const double ahead = dir == 0 ? u : dir == 1 ? v : dir == 2 ? -u : -v;
            const double side = dir == 0 || dir == 2 ? v : u;
            if (ahead > -0.4 && ahead < 0.4 && std::abs(side) < (0.4 - ahead) * 0.6) {
              c = {255, 0, 0};
            }
          }
          const size_t k = static_cast<size_t>(((y * kTile + py) * img.width + x * kTile + px) * 3);
          img.rgb[k] = c[0];
          img.rgb[k + 1] = c[1];
          img.rgb[k + 2] = c[2];
        }
      }
    }
  }
  return img;
}

}  // namespace

std::vector<env::RgbImage> CrossingEnv::RenderImages() const {
  std::vector<env::RgbImage> images;
  const auto full = EncodeFullGrid(true);
  images.push_back(DrawEncoding(std::string(variant_.name) + " full grid", full.data(),
                                grid_.width(), grid_.height(), -1, -1, agent_dir_));
  std::array<uint8_t, kViewEncodingSize> view{};
  EncodeObservation(view);
  images.push_back(DrawEncoding("agent view", view.data(), kViewSize, kViewSize, kViewSize / 2,
                                kViewSize - 1, 3));
  return images;
}

nlohmann::json CrossingEnv::GetState() const {
  const NumpyPcg64::State& s = rng_.bit_generator().state();
  nlohmann::json j;
  j["layout"] = grid_.ToStrings();
  j["agent"] = {agent_x_, agent_y_};
  j["dir"] = agent_dir_;
  j["step_count"] = step_count_;
  j["rng"] = {{"state", Hex128(s.state)},
              {"inc", Hex128(s.inc)},
              {"has_uint32", s.has_uint32},
              {"uinteger", s.uinteger}};
  return j;
}

void CrossingEnv::SetState(const nlohmann::json& state) {
  try {
    Grid grid = Grid::FromStrings(state.at("layout").get<std::vector<std::string>>());
    if (grid.width() != grid_.width() || grid.height() != grid_.height()) {
      throw RuntimeFailure("minigrid state: layout size does not match the variant");
    }
    const int x = state.at("agent").at(0).get<int>();
    const int y = state.at("agent").at(1).get<int>();
    const int dir = state.at("dir").get<int>();
    const int steps = state.at("step_count").get<int>();
    if (!grid.InBounds(x, y) || dir < 0 || dir > 3 || steps < 0) {
      throw RuntimeFailure("minigrid state: agent position, direction or step count invalid");
    }
    NumpyPcg64::State s;
    const auto& r = state.at("rng");
    s.state = ParseHex128(r.at("state").get<std::string>());
    s.inc = ParseHex128(r.at("inc").get<std::string>());
    s.has_uint32 = r.at("has_uint32").get<bool>();
    s.uinteger = r.at("uinteger").get<uint32_t>();
    grid_ = std::move(grid);
    InvalidateViewCache();
    agent_x_ = x;
    agent_y_ = y;
    agent_dir_ = dir;
    step_count_ = steps;
    rng_.bit_generator().set_state(s);
  } catch (const nlohmann::json::exception& e) {
    throw RuntimeFailure(std::string("minigrid state: malformed checkpoint: ") + e.what());
  }
}

namespace {

env::EnvironmentType MakeMinigridType() {
  auto type = env::MakeEnvironmentType<CrossingOptions, CrossingEnv>(
      "minigrid",
      "Minigrid SimpleCrossing/LavaCrossing S9 N1-N3 (Farama-exact layouts per seed; MG10 tasks)",
      "discrete", CrossingSchema(),
      {{"--name", "name", "variant, e.g. SimpleCrossingS9N1 or LavaCrossingS9N2"},
       {"--num-actions", "num_actions", "3 (left/right/forward) or 7 (Minigrid's full set)"},
       {"--layout-seed", "fixed_layout_seed", "fixed layout seed (-1: from the reset seed)"},
       {"--max-steps", "max_steps", "time limit (0: 4 * size^2)"}});
  type.shipped_configs = {
      "simplecrossing_s9n1_seed860.yaml", "simplecrossing_s9n1_seed861.yaml",
      "simplecrossing_s9n2_seed860.yaml", "simplecrossing_s9n2_seed861.yaml",
      "simplecrossing_s9n3_seed860.yaml", "simplecrossing_s9n3_seed861.yaml",
      "lavacrossing_s9n1_seed860.yaml",   "lavacrossing_s9n1_seed861.yaml",
      "lavacrossing_s9n2_seed860.yaml",   "lavacrossing_s9n2_seed861.yaml",
  };
  return type;
}

}  // namespace

}  // namespace neuromod::minigrid

NEUROMOD_REGISTER_ENVIRONMENT(::neuromod::minigrid::MakeMinigridType());
