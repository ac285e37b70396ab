#include "neuromod/evolution/task_env.h"

#include <cstring>

#include "neuromod/core/error.h"
#include "neuromod/envs/ctgraph/ctgraph.h"
#include "neuromod/envs/ctgraph/ctgraph_images.h"
#include "neuromod/envs/tmaze/tmaze.h"

namespace neuromod::evolution {
namespace {
using internal::Concat;

// CT-graph: id = 3·image + variant, variant 0 = the image as stored, 1 = with the reward cue
// block at 0 (a leaf without reward), 2 = with the cue at the high value (the rewarded leaf).
class CtGraphTask : public TaskEnvironment {
 public:
  explicit CtGraphTask(const envs::ctgraph::CTGraphOptions& options)
      : env_(options), obs_(env_.observation_space().bytes()) {
    if (options.observation != "image" || options.noise_on_images_on_read != 0 ||
        options.small_rotation_on_read > 1 || options.reward_distribution != "needle_in_haystack" ||
        options.stochastic_sampling || options.wait_prob != 0.0 ||
        options.max_static_reward_episodes > 0) {
      throw UsageError(
          "evolution: the CT-graph config must have deterministic observations and rewards "
          "(image observations, no noise or rotation on read, needle_in_haystack, "
          "wait_prob 0, no automatic goal changes)");
    }
    const size_t bytes = obs_.size();
    const auto dataset = env_.dataset();
    const int images = options.nr_of_images;
    table_.resize(bytes * static_cast<size_t>(3 * images));
    const uint8_t high = static_cast<uint8_t>(254 - options.noise_on_images_on_read);
    for (int i = 0; i < images; ++i) {
      for (int variant = 0; variant < 3; ++variant) {
        uint8_t* dst = table_.data() + bytes * static_cast<size_t>(3 * i + variant);
        std::memcpy(dst, dataset.data() + bytes * static_cast<size_t>(i), bytes);
        if (variant == 0) continue;
        const uint8_t cue = variant == 2 ? high : 0;
        for (int r = envs::ctgraph::kCueBegin; r < envs::ctgraph::kCueEnd; ++r) {
          std::memset(dst + r * envs::ctgraph::kImageSide + envs::ctgraph::kCueBegin, cue,
                      envs::ctgraph::kCueEnd - envs::ctgraph::kCueBegin);
        }
      }
    }
  }
  int num_goals() const override { return static_cast<int>(env_.num_leaves()); }
  void SetGoal(int goal) override { env_.SetGoal(goal); }
  int Reset() override {
    env_.Reset(0, obs_);
    return Id(0.0);
  }
  TaskStep Step(int64_t action) override {
    const env::StepResult r = env_.Step(env::Action::Discrete(action), obs_);
    return {r.reward, r.done(), r.done() ? -1 : Id(r.reward)};
  }
  int num_observations() const override { return static_cast<int>(table_.size() / obs_.size()); }
  std::span<const uint8_t> observation(int id) const override {
    return std::span<const uint8_t>(table_).subspan(static_cast<size_t>(id) * obs_.size(),
                                                    obs_.size());
  }
  const env::Space& observation_space() const override { return env_.observation_space(); }
  std::span<const std::byte> last_observation() const override { return obs_; }
  std::string_view state_name() const override { return env_.state_name(); }

 private:
  int Id(double reward) const {
    int variant = 0;
    if (env_.state_type() == envs::ctgraph::StateType::kEnd) variant = reward > 0.0 ? 2 : 1;
    return 3 * env_.current_image() + variant;
  }
  envs::ctgraph::CTGraph env_;
  std::vector<std::byte> obs_;
  std::vector<uint8_t> table_;
};

class TMazeTask : public TaskEnvironment {
 public:
  explicit TMazeTask(const envs::tmaze::TMazeOptions& options)
      : env_(options), obs_(env_.observation_space().bytes()) {}
  int num_goals() const override { return envs::tmaze::kNumGoals; }
  void SetGoal(int goal) override { env_.SetGoal(goal); }
  int Reset() override {
    env_.Reset(0, obs_);
    return env_.observation_id();
  }
  TaskStep Step(int64_t action) override {
    const env::StepResult r = env_.Step(env::Action::Discrete(action), obs_);
    return {r.reward, r.done(), r.done() ? -1 : env_.observation_id()};
  }
  int num_observations() const override { return env_.num_observation_ids(); }
  std::span<const uint8_t> observation(int id) const override { return env_.view(id); }
  const env::Space& observation_space() const override { return env_.observation_space(); }
  std::span<const std::byte> last_observation() const override { return obs_; }
  std::string_view state_name() const override { return env_.state_name(); }

 private:
  envs::tmaze::TMaze env_;
  std::vector<std::byte> obs_;
};

}  // namespace

std::unique_ptr<TaskEnvironment> MakeTaskEnvironment(const std::string& env_name,
                                                     const Json& config) {
  if (env_name == "ctgraph") {
    return std::make_unique<CtGraphTask>(envs::ctgraph::CTGraphSchema().Parse(config));
  }
  if (env_name == "tmaze") {
    return std::make_unique<TMazeTask>(envs::tmaze::TMazeSchema().Parse(config));
  }
  throw UsageError(Concat("evolution: environment '", env_name,
                          "' has no task adapter (available: ctgraph, tmaze)"));
}

}  // namespace neuromod::evolution
