#include "neuromod/envs/ctgraph/ctgraph.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <type_traits>
#include <utility>

#include "neuromod/core/error.h"
#include "neuromod/core/random/numpy_random_state.h"
#include "neuromod/env/registry.h"
#include "neuromod/envs/ctgraph/ctgraph_images.h"

namespace neuromod::envs::ctgraph {

namespace {

using Options = CTGraphOptions;
using internal::Concat;

// Guards b^d and the state counts against overflow; far beyond any dataset that could back it.
constexpr int64_t kMaxLeaves = int64_t{1} << 30;

struct GraphCounts {
  int64_t leaves = 1;     // b^d
  int64_t waits = 0;      // Σ_{i=0..d} b^i
  int64_t decisions = 0;  // Σ_{i=0..d-1} b^i
};

// Returns std::nullopt if b^d exceeds kMaxLeaves.
std::optional<GraphCounts> CountStates(int depth, int branching) {
  GraphCounts counts;
  int64_t level = 1;  // b^i
  for (int i = 0; i <= depth; ++i) {
    counts.waits += level;
    if (i < depth) counts.decisions += level;
    if (i == depth) break;
    if (level > kMaxLeaves / branching) return std::nullopt;
    level *= branching;
  }
  counts.leaves = level;
  return counts;
}

std::string RangeText(const std::vector<int>& range) {
  std::string text = "[";
  for (size_t i = 0; i < range.size(); ++i) text += (i ? ", " : "") + std::to_string(range[i]);
  return text + "]";
}

void ValidateOptions(const Options& o, const std::string& prefix) {
  const auto counts = CountStates(o.depth, o.branching_factor);
  if (!counts) {
    throw ConfigError(Concat("config keys '", prefix, "graph_shape.depth' = ", o.depth, " and '",
                             prefix, "graph_shape.branching_factor' = ", o.branching_factor,
                             ": the graph would have more than 2^30 leaves"));
  }
  struct Range {
    const char* key;
    const std::vector<int>* value;
  };
  const Range ranges[] = {{"observations.wait_states", &o.wait_states},
                          {"observations.decision_states", &o.decision_states},
                          {"observations.graph_ends", &o.graph_ends}};
  for (const auto& r : ranges) {
    const auto& v = *r.value;
    if (v.size() != 2 || v[0] > v[1]) {
      throw ConfigError(Concat("config key '", prefix, r.key, "': value ", RangeText(v),
                               " is not allowed; expected an inclusive image-index range [lo, hi] "
                               "with lo <= hi"));
    }
    if (v[0] < 2) {
      throw ConfigError(Concat("config key '", prefix, r.key, "': range ", RangeText(v),
                               " starts below 2; images 0 and 1 are reserved for the home and "
                               "crash states"));
    }
    if (v[1] >= o.nr_of_images) {
      throw ConfigError(Concat("config key '", prefix, r.key, "': range ", RangeText(v),
                               " reaches image ", v[1], " but '", prefix,
                               "image_dataset.nr_of_images' is ", o.nr_of_images,
                               " (valid indices 0..", o.nr_of_images - 1, ")"));
    }
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      const auto& a = *ranges[i].value;
      const auto& b = *ranges[j].value;
      if (a[0] <= b[1] && b[0] <= a[1]) {
        throw ConfigError(Concat("config keys '", prefix, ranges[i].key, "' ", RangeText(a),
                                 " and '", prefix, ranges[j].key, "' ", RangeText(b),
                                 " overlap; each state type needs its own images"));
      }
    }
  }
  const auto size = [](const std::vector<int>& v) { return int64_t{v[1]} - v[0] + 1; };
  if (o.mdp_wait_states && size(o.wait_states) < counts->waits) {
    throw ConfigError(Concat("config key '", prefix, "observations.wait_states': range ",
                             RangeText(o.wait_states), " holds ", size(o.wait_states),
                             " images, but a depth-", o.depth, ", branching-", o.branching_factor,
                             " graph has ", counts->waits, " wait states and '", prefix,
                             "observations.MDP_wait_s' is true (each needs its own image); widen "
                             "the range or set MDP_wait_s to false"));
  }
  if (o.mdp_decision_states && size(o.decision_states) < counts->decisions) {
    throw ConfigError(Concat("config key '", prefix, "observations.decision_states': range ",
                             RangeText(o.decision_states), " holds ", size(o.decision_states),
                             " images, but a depth-", o.depth, ", branching-", o.branching_factor,
                             " graph has ", counts->decisions, " decision states and '", prefix,
                             "observations.MDP_decision_s' is true (each needs its own image); "
                             "widen the range (see configs/envs/ctgraph/ for one per depth) or "
                             "set MDP_decision_s to false"));
  }
  if (o.goal < -1 || o.goal >= counts->leaves) {
    throw ConfigError(Concat("config key '", prefix, "goal': value ", o.goal,
                             " is not allowed; expected -1 (the reference's random goal) or a "
                             "leaf index in [0, ",
                             counts->leaves - 1, "] for depth ", o.depth, ", branching ",
                             o.branching_factor));
  }
  if (o.min_static_reward_episodes > 0 && o.max_static_reward_episodes > 0 &&
      o.min_static_reward_episodes >= o.max_static_reward_episodes) {
    throw ConfigError(Concat("config keys '", prefix, "reward.min_static_reward_episodes' = ",
                             o.min_static_reward_episodes, " and '", prefix,
                             "reward.max_static_reward_episodes' = ", o.max_static_reward_episodes,
                             ": automatic goal changes need min < max (set either to 0 to "
                             "disable them)"));
  }
  if (o.observation == "image" && o.noise_on_images_on_read > 253) {
    throw ConfigError(Concat("config key '", prefix,
                             "image_dataset.noise_on_images_on_read': value ",
                             o.noise_on_images_on_read,
                             " leaves no image contrast (high value = 254 - noise); expected a "
                             "value in [0, 253]"));
  }
}

template <class F>
Check<F> Rule(std::function<bool(const F&)> ok, std::string allowed) {
  return
      [ok = std::move(ok), allowed = std::move(allowed)](const F& v) -> std::optional<std::string> {
        if (ok(v)) return std::nullopt;
        return allowed;
      };
}

constexpr int64_t kMaxSeed = 4294967295LL;  // numpy's RandomState seed range

}  // namespace

const Schema<CTGraphOptions>& CTGraphSchema() {
  static const Schema<Options>* schema = [] {
    auto* s = new Schema<Options>;
    s->Add("general_seed", &Options::general_seed,
           "seed of RandomState(general_seed), whose first draw is the default goal path, and "
           "the initial seed of the instance's own RNG",
           InRange<int64_t>(0, kMaxSeed));
    s->Add("graph_shape.depth", &Options::depth, "number of sequential decisions d",
           Rule<int>([](const int& d) { return d >= 1; },
                     "a value >= 1 (the reference silently clamps smaller depths to 1; neuromod "
                     "rejects them)"));
    s->Add("graph_shape.branching_factor", &Options::branching_factor,
           "branches b per decision point (actions: 0 = wait, 1..b = branch)",
           Rule<int>([](const int& b) { return b >= 2; },
                     "a value >= 2 (the reference silently clamps smaller values to 2; neuromod "
                     "rejects them)"));
    s->Add("graph_shape.wait_prob", &Options::wait_prob,
           "probability that action 0 in a wait state stays in it",
           Rule<double>([](const double& p) { return p >= 0.0 && p < 1.0; },
                        "a value in [0, 1) (the reference silently replaces other values by 0; "
                        "neuromod rejects them)"));
    s->Add("reward.high_reward_value", &Options::high_reward_value, "reward on the goal leaf",
           Rule<double>([](const double& r) { return r > 0.0 && std::isfinite(r); },
                        "a finite value > 0 (the reward cue is scaled by reward / high value)"));
    s->Add("reward.crash_reward_value", &Options::crash_reward_value,
           "reward for a wrong action (the episode ends)",
           Rule<double>([](const double& r) { return std::isfinite(r); }, "a finite number"));
    s->Add("reward.stochastic_sampling", &Options::stochastic_sampling,
           "add r * N(0, reward_std) noise to the leaf reward (dev semantics)");
    s->Add("reward.reward_std", &Options::reward_std, "relative standard deviation of the noise",
           AtLeast(0.0));
    s->Add("reward.reward_distribution", &Options::reward_distribution,
           "needle_in_haystack (high value only on the goal leaf) or linear (depth-weighted "
           "match of the path)",
           OneOf({"needle_in_haystack", "linear"}));
    s->Add("reward.min_static_reward_episodes", &Options::min_static_reward_episodes,
           "with max > 0 as well: the goal is re-drawn every U[min, max) episodes; <= 0 disables");
    s->Add("reward.max_static_reward_episodes", &Options::max_static_reward_episodes,
           "see min_static_reward_episodes");
    s->Add("observations.MDP_decision_s", &Options::mdp_decision_states,
           "each decision state shows its own image (else a random one of its range per visit)");
    s->Add("observations.MDP_wait_s", &Options::mdp_wait_states,
           "each wait state shows its own image (else a random one of its range per visit)");
    s->Add("observations.wait_states", &Options::wait_states,
           "inclusive image-index range [lo, hi] of wait states");
    s->Add("observations.decision_states", &Options::decision_states,
           "inclusive image-index range [lo, hi] of decision states");
    s->Add("observations.graph_ends", &Options::graph_ends,
           "inclusive image-index range [lo, hi] of leaves (graph ends)");
    s->Add("image_dataset.seed", &Options::image_seed,
           "seed of the RandomState that draws the image dataset", InRange<int64_t>(0, kMaxSeed));
    s->Add("image_dataset.nr_of_images", &Options::nr_of_images,
           "dataset size (image 0 = home, 1 = crash)", AtLeast(3));
    s->Add("image_dataset.noise_on_images_on_read", &Options::noise_on_images_on_read,
           "uniform integer noise in [0, n] added to every pixel on read; images use high value "
           "254 - n",
           InRange(0, 254));
    s->Add("image_dataset.small_rotation_on_read", &Options::small_rotation_on_read,
           "images are rotated by randint(0, n) degrees on read (1: never)",
           Rule<int>([](const int& r) { return r >= 1 && r <= 360; },
                     "a value in [1, 360] (randint(0, n) needs n >= 1)"));
    s->Add("observation", &Options::observation,
           "image: 12x12 uint8 images; onehot: one-hot vectors of nr_of_images + 1 (the "
           "reference's image_dataset.1D mode)",
           OneOf({"image", "onehot"}));
    s->Add("goal", &Options::goal,
           "rewarded leaf, its path in base b (first decision most significant); -1: the "
           "reference's random path from RandomState(general_seed)");
    s->Add("end_on_arrival", &Options::end_on_arrival,
           "end the episode on entering a leaf (the reference ends it on the next action)");
    s->Add("max_episode_steps", &Options::max_episode_steps,
           "time limit (truncation) in steps; 0: none, as in the reference", AtLeast(int64_t{0}));
    s->Validate(ValidateOptions);
    return s;
  }();
  return *schema;
}

std::string_view StateTypeName(StateType type) {
  switch (type) {
    case StateType::kHome:
      return "home";
    case StateType::kWait:
      return "wait";
    case StateType::kDecision:
      return "decision";
    case StateType::kEnd:
      return "end";
    case StateType::kCrash:
      return "crash";
  }
  return "";
}

CTGraph::CTGraph(const CTGraphOptions& options)
    // Round-trips through the schema so that directly constructed instances are validated too.
    : options_(CTGraphSchema().Parse(CTGraphSchema().ToJson(options))),
      depth_(options_.depth),
      branching_(options_.branching_factor),
      num_leaves_(CountStates(depth_, branching_)->leaves),
      onehot_(options_.observation == "onehot"),
      mdp_any_(options_.mdp_decision_states || options_.mdp_wait_states),
      deterministic_reads_(options_.noise_on_images_on_read == 0 &&
                           (onehot_ || options_.small_rotation_on_read <= 1)),
      linear_reward_(options_.reward_distribution == "linear"),
      obs_bytes_(onehot_ ? static_cast<size_t>(options_.nr_of_images) + 1 : kImagePixels),
      high_value_(254.0 - options_.noise_on_images_on_read),
      rng_(static_cast<uint64_t>(options_.general_seed)) {
  const auto set_range = [this](StateType type, int lo, int hi) {
    range_start_[static_cast<size_t>(type)] = lo;
    range_size_[static_cast<size_t>(type)] = hi - lo + 1;
  };
  set_range(StateType::kHome, 0, 0);
  set_range(StateType::kWait, options_.wait_states[0], options_.wait_states[1]);
  set_range(StateType::kDecision, options_.decision_states[0], options_.decision_states[1]);
  set_range(StateType::kEnd, options_.graph_ends[0], options_.graph_ends[1]);
  set_range(StateType::kCrash, 1, 1);

  dataset_ = SharedDataset(onehot_, static_cast<uint32_t>(options_.image_seed),
                           options_.nr_of_images, options_.noise_on_images_on_read);
  read_scratch_.assign(obs_bytes_, 0.0);
  if (onehot_) {
    observation_space_ =
        env::Space::Box({static_cast<int64_t>(obs_bytes_)}, env::DType::kUInt8, 0, 255);
  } else {
    observation_space_ = env::Space::Box({kImageSide, kImageSide}, env::DType::kUInt8, 0, 255);
  }
  action_space_ = env::Space::Discrete(branching_ + 1);
  path_.assign(static_cast<size_t>(depth_), -1);
  goal_path_.assign(static_cast<size_t>(depth_), 0);

  // complete_reset(): the task-change period, then the goal path.
  if (options_.min_static_reward_episodes > 0 && options_.max_static_reward_episodes > 0) {
    static_period_ =
        rng_.Between(options_.min_static_reward_episodes, options_.max_static_reward_episodes - 1);
  }
  if (options_.goal >= 0) {
    SetGoal(options_.goal);
  } else {
    NumpyRandomState general(static_cast<uint32_t>(options_.general_seed));
    int64_t leaf = 0;
    for (int i = 0; i < depth_; ++i) leaf = leaf * branching_ + general.RandInt(0, branching_);
    SetGoal(leaf);
  }
  episode_over_ = true;  // Reset() must come first
}

std::optional<int64_t> CTGraph::max_episode_steps() const {
  if (options_.max_episode_steps > 0) return options_.max_episode_steps;
  return std::nullopt;
}

void CTGraph::CheckBuffer(std::span<std::byte> obs) const {
  if (obs.size() < obs_bytes_) {
    throw UsageError(Concat("environment 'ctgraph': observation buffer has ", obs.size(),
                            " bytes; expected ", obs_bytes_));
  }
}

void CTGraph::Reset(uint64_t seed, std::span<std::byte> obs) {
  rng_.Seed(seed);
  Reset(obs);
}

void CTGraph::Reset(std::span<std::byte> obs) {
  CheckBuffer(obs);
  StartEpisode(obs);
  steps_ = 0;
  episode_over_ = false;
}

void CTGraph::StartEpisode(std::span<std::byte> obs) {
  state_ = StateType::kHome;
  decisions_ = 0;
  node_code_ = 1;
  std::fill(path_.begin(), path_.end(), -1);
  Emit(ImageIndex(), obs);
}

env::StepResult CTGraph::Step(const env::Action& action, std::span<std::byte> obs) {
  if (episode_over_) {
    throw UsageError(
        "environment 'ctgraph': Step() called after the episode ended (or before the first "
        "Reset()); call Reset() first");
  }
  const int64_t a = action.index;
  if (a < 0 || a > branching_) ValidateAction(action);  // throws UsageError
  CheckBuffer(obs);

  ++steps_;
  if (steps_ == 1) {  // first step of an episode: the reference's task-change bookkeeping
    ++episode_counter_;
    ++static_counter_;
    if (static_counter_ == static_period_) ResetStaticReward();
  }

  env::StepResult result;
  switch (state_) {
    case StateType::kHome:
      state_ = StateType::kWait;
      Emit(ImageIndex(), obs);
      break;
    case StateType::kWait:
      if (a != 0) {
        state_ = StateType::kCrash;
        Emit(ImageIndex(), obs);
        result.reward = options_.crash_reward_value;
        result.terminated = true;
      } else if (options_.wait_prob > 0.0 && rng_.Uniform() < options_.wait_prob) {
        Emit(ImageIndex(), obs);  // stay in this wait state
      } else if (decisions_ == depth_) {
        state_ = StateType::kEnd;
        result.reward = LeafReward();
        Emit(ImageIndex(), obs);
        AddRewardCue(result.reward, obs);
        result.terminated = options_.end_on_arrival;
      } else {
        state_ = StateType::kDecision;
        Emit(ImageIndex(), obs);
      }
      break;
    case StateType::kDecision:
      if (a == 0) {
        state_ = StateType::kCrash;
        Emit(ImageIndex(), obs);
        result.reward = options_.crash_reward_value;
        result.terminated = true;
      } else {
        const int branch = static_cast<int>(a) - 1;
        path_[static_cast<size_t>(decisions_)] = branch;
        ++decisions_;
        node_code_ = node_code_ * branching_ + branch;
        state_ = StateType::kWait;
        Emit(ImageIndex(), obs);
      }
      break;
    case StateType::kEnd:
      // Any action: the reference resets internally and returns the home image with done.
      StartEpisode(obs);
      result.terminated = true;
      break;
    case StateType::kCrash:
      NEUROMOD_CHECK(false, "ctgraph: stepping from the crash state (the episode had ended)");
  }
  if (result.terminated) {
    episode_over_ = true;
  } else if (options_.max_episode_steps > 0 && steps_ >= options_.max_episode_steps) {
    result.truncated = true;
    episode_over_ = true;
  }
  return result;
}

int CTGraph::DrawFromRange(StateType type) {
  const auto t = static_cast<size_t>(type);
  if (range_size_[t] == 1) return range_start_[t];  // randint over one value draws nothing
  return range_start_[t] + static_cast<int>(rng_.Below(static_cast<uint64_t>(range_size_[t])));
}

int CTGraph::ImageIndex() {
  if (!mdp_any_) return DrawFromRange(state_);
  switch (state_) {
    case StateType::kHome:
      return 0;
    case StateType::kCrash:
      return 1;
    case StateType::kWait:
      if (!options_.mdp_wait_states) return DrawFromRange(state_);
      break;
    case StateType::kDecision:
      if (!options_.mdp_decision_states) return DrawFromRange(state_);
      break;
    case StateType::kEnd:
      break;
  }
  const auto t = static_cast<size_t>(state_);
  const int64_t code = decisions_ == 0 ? 0 : node_code_;
  return static_cast<int>(std::max<int64_t>(code - 1, 0) % range_size_[t]) + range_start_[t];
}

void CTGraph::Emit(int index, std::span<std::byte> obs) {
  current_image_ = index;
  const uint8_t* src = dataset_->data() + static_cast<size_t>(index) * obs_bytes_;
  auto* dst = reinterpret_cast<uint8_t*>(obs.data());
  if (deterministic_reads_) {
    std::memcpy(dst, src, obs_bytes_);
    return;
  }
  // getNoisyImage: uniform integer noise in [0, noise] on every element, then (2D only) a
  // rotation by randint(0, small_rotation_on_read) degrees.
  const int noise = options_.noise_on_images_on_read;
  for (size_t i = 0; i < obs_bytes_; ++i) {
    read_scratch_[i] = static_cast<double>(src[i]) +
                       (noise > 0 ? static_cast<double>(rng_.Between(0, noise)) : 0.0);
  }
  int angle = 0;
  if (!onehot_ && options_.small_rotation_on_read > 1) {
    angle = static_cast<int>(rng_.Below(static_cast<uint64_t>(options_.small_rotation_on_read)));
  }
  if (angle == 0) {  // a rotation by 0 degrees is the identity
    for (size_t i = 0; i < obs_bytes_; ++i) dst[i] = static_cast<uint8_t>(read_scratch_[i]);
    return;
  }
  RotateToUInt8(std::span<const double, kImagePixels>(read_scratch_.data(), kImagePixels), angle,
                std::span<uint8_t, kImagePixels>(dst, kImagePixels));
}

void CTGraph::AddRewardCue(double reward, std::span<std::byte> obs) const {
  const double value = std::clamp(high_value_ * (reward / options_.high_reward_value), 0.0, 255.0);
  const auto cue = static_cast<uint8_t>(value);  // astype(uint8): truncation
  auto* dst = reinterpret_cast<uint8_t*>(obs.data());
  if (onehot_) {
    dst[obs_bytes_ - 1] = cue;
    return;
  }
  for (int r = kCueBegin; r < kCueEnd; ++r) {
    std::memset(dst + r * kImageSide + kCueBegin, cue, kCueEnd - kCueBegin);
  }
}

double CTGraph::LeafReward() {
  double reward;
  if (linear_reward_) {
    // Σ_k w_k (1 − |goal_k − path_k|) / Σ_k w_k · high, with w = (d, d−1, ..., 1).
    int64_t score = 0;
    int64_t total = 0;
    for (int k = 0; k < depth_; ++k) {
      const int64_t w = depth_ - k;
      const auto uk = static_cast<size_t>(k);
      score += w * (1 - std::abs(goal_path_[uk] - path_[uk]));
      total += w;
    }
    reward = static_cast<double>(score) / static_cast<double>(total) * options_.high_reward_value;
  } else {
    // high · floor(1 − mean(|goal − path| / (b − 1))): high on an exact match, else 0.
    reward = node_code_ == goal_code_ ? options_.high_reward_value : 0.0;
  }
  if (options_.stochastic_sampling) {
    reward = reward + reward * (options_.reward_std * rng_.Normal());
  }
  return reward;
}

std::vector<int> CTGraph::LeafPath(int64_t leaf) const {
  std::vector<int> path(static_cast<size_t>(depth_));
  for (int k = depth_ - 1; k >= 0; --k) {
    path[static_cast<size_t>(k)] = static_cast<int>(leaf % branching_);
    leaf /= branching_;
  }
  return path;
}

void CTGraph::SetGoal(int64_t leaf) {
  if (leaf < 0 || leaf >= num_leaves_) {
    throw UsageError(Concat("environment 'ctgraph': goal leaf ", leaf,
                            " is out of range; valid leaves are 0..", num_leaves_ - 1));
  }
  goal_leaf_ = leaf;
  goal_code_ = num_leaves_ + leaf;
  const auto path = LeafPath(leaf);
  std::copy(path.begin(), path.end(), goal_path_.begin());
}

void CTGraph::ResetStaticReward() {
  static_period_ =
      rng_.Between(options_.min_static_reward_episodes, options_.max_static_reward_episodes - 1);
  static_counter_ = 0;
  int64_t leaf = 0;
  for (int i = 0; i < depth_; ++i) {
    leaf = leaf * branching_ + static_cast<int64_t>(rng_.Below(static_cast<uint64_t>(branching_)));
  }
  SetGoal(leaf);
}

std::vector<int64_t> CTGraph::OptimalActions(int64_t leaf) const {
  if (leaf < 0 || leaf >= num_leaves_) {
    throw UsageError(Concat("environment 'ctgraph': leaf ", leaf,
                            " is out of range; valid leaves are 0..", num_leaves_ - 1));
  }
  std::vector<int64_t> actions = {0};  // any action leaves home
  for (int branch : LeafPath(leaf)) {
    actions.push_back(0);           // wait → decision point
    actions.push_back(branch + 1);  // take the branch
  }
  actions.push_back(0);                                // last wait → leaf (reward)
  if (!options_.end_on_arrival) actions.push_back(0);  // any action ends the episode
  return actions;
}

double CTGraph::RandomSuccessProbability() const {
  return std::pow(1.0 / (branching_ + 1), 2 * depth_ + 1);
}

nlohmann::json CTGraph::Describe() const {
  const auto counts = *CountStates(depth_, branching_);
  nlohmann::json j;
  j["depth"] = depth_;
  j["branching"] = branching_;
  j["num_leaves"] = num_leaves_;
  j["goal"] = goal_leaf_;
  j["goal_path"] = goal_path_;
  j["optimal_actions"] = OptimalActions(goal_leaf_);
  j["p_random_success"] = RandomSuccessProbability();
  j["observation"] = options_.observation;
  j["nr_of_images"] = options_.nr_of_images;
  j["wait_states"] = counts.waits;
  j["decision_states"] = counts.decisions;
  j["mdp_size"] = 2 * counts.waits + 2;
  j["end_on_arrival"] = options_.end_on_arrival;
  j["wait_prob"] = options_.wait_prob;
  j["reward_distribution"] = options_.reward_distribution;
  return j;
}

std::vector<env::LabelledObservation> CTGraph::DistinctObservations() const {
  std::vector<env::LabelledObservation> result;
  const auto type_of = [this](int i) -> std::string_view {
    if (i == 0) return "home";
    if (i == 1) return "crash";
    for (StateType t : {StateType::kWait, StateType::kDecision, StateType::kEnd}) {
      const auto u = static_cast<size_t>(t);
      if (i >= range_start_[u] && i < range_start_[u] + range_size_[u]) return StateTypeName(t);
    }
    return "unused";
  };
  for (int i = 0; i < options_.nr_of_images; ++i) {
    env::LabelledObservation o;
    o.label = std::to_string(i) + " " + std::string(type_of(i));
    const auto* begin = dataset_->data() + static_cast<size_t>(i) * obs_bytes_;
    o.pixels.assign(begin, begin + obs_bytes_);
    result.push_back(std::move(o));
  }
  return result;
}

namespace {
static_assert(std::is_trivially_copyable_v<Rng> && sizeof(Rng) == 4 * sizeof(uint64_t),
              "CTGraph checkpoints copy Rng's four state words");
}  // namespace

nlohmann::json CTGraph::GetState() const {
  uint64_t words[4];
  std::memcpy(words, &rng_, sizeof(words));
  nlohmann::json j;
  j["state"] = static_cast<int>(state_);
  j["decisions"] = decisions_;
  j["node_code"] = node_code_;
  j["path"] = path_;
  j["steps"] = steps_;
  j["episode_over"] = episode_over_;
  j["current_image"] = current_image_;
  j["goal"] = goal_leaf_;
  j["episode_counter"] = episode_counter_;
  j["static_counter"] = static_counter_;
  j["static_period"] = static_period_;
  j["rng"] = std::vector<uint64_t>(words, words + 4);
  return j;
}

void CTGraph::SetState(const nlohmann::json& state) {
  try {
    const int type = state.at("state").get<int>();
    const int decisions = state.at("decisions").get<int>();
    const auto path = state.at("path").get<std::vector<int>>();
    const auto words = state.at("rng").get<std::vector<uint64_t>>();
    const int image = state.at("current_image").get<int>();
    if (type < 0 || type > 4 || decisions < 0 || decisions > depth_ ||
        path.size() != path_.size() || words.size() != 4 || image < 0 ||
        image >= options_.nr_of_images) {
      throw UsageError("inconsistent values");
    }
    SetGoal(state.at("goal").get<int64_t>());
    state_ = static_cast<StateType>(type);
    decisions_ = decisions;
    node_code_ = state.at("node_code").get<int64_t>();
    std::copy(path.begin(), path.end(), path_.begin());
    steps_ = state.at("steps").get<int64_t>();
    episode_over_ = state.at("episode_over").get<bool>();
    current_image_ = image;
    episode_counter_ = state.at("episode_counter").get<int64_t>();
    static_counter_ = state.at("static_counter").get<int64_t>();
    static_period_ = state.at("static_period").get<int64_t>();
    std::memcpy(static_cast<void*>(&rng_), words.data(), 4 * sizeof(uint64_t));
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(Concat("environment 'ctgraph': invalid checkpoint state: ", e.what()));
  } catch (const UsageError& e) {
    throw UsageError(Concat("environment 'ctgraph': invalid checkpoint state: ", e.what()));
  }
}

namespace {
env::EnvironmentType MakeCTGraphType() {
  auto type = env::MakeEnvironmentType<CTGraphOptions, CTGraph>(
      "ctgraph",
      "Configurable Tree graph: depth-d, branching-b decision tree with image observations "
      "(Soltoggio et al.; thesis Ch. 3-5)",
      "discrete", CTGraphSchema(),
      {{"--depth", "graph_shape.depth", "tree depth d (number of decisions)"},
       {"--branching", "graph_shape.branching_factor", "branching factor b"},
       {"--goal", "goal", "rewarded leaf index (-1: the reference's random goal)"},
       {"--observation", "observation", "image | onehot"},
       {"--wait-prob", "graph_shape.wait_prob", "probability of staying in a wait state"}});
  type.shipped_configs = {"d2_imgseed1_pomdp_wait.yaml",
                          "d3_imgseed1_pomdp_wait.yaml",
                          "d4_imgseed1_pomdp_wait.yaml",
                          "d5_imgseed1_pomdp_wait.yaml",
                          "d2_imgseed1.yaml",
                          "d2_imgseed2.yaml",
                          "d3_imgseed1.yaml",
                          "metarl_d2.yaml",
                          "metarl_d2_b3.yaml",
                          "metarl_d3.yaml",
                          "metarl_d4.yaml",
                          "penna_d2.yaml",
                          "penna_d3.yaml"};
  return type;
}
}  // namespace

NEUROMOD_REGISTER_ENVIRONMENT(MakeCTGraphType());

}  // namespace neuromod::envs::ctgraph
