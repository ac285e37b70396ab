#include "neuromod/systems/metarl/engine_policy.h"

#include <cstring>

#include "neuromod/core/error.h"

namespace neuromod::metarl {

EnginePolicy::EnginePolicy(const MlpLayout& layout, const env::Space& observation_space,
                           const env::Space& action_space, uint64_t seed)
    : layout_(layout),
      observation_space_(observation_space),
      action_space_(action_space),
      engine_(layout),
      head_(layout),
      encoder_(observation_space, 0, 1.0 / 255.0),
      rng_(seed) {
  NEUROMOD_CHECK(encoder_.obs_dim() == layout.spec().obs_dim, "policy: observations have ",
                 encoder_.obs_dim(), " values, the network expects ", layout.spec().obs_dim);
  NEUROMOD_CHECK(action_space.is_discrete() == (layout.spec().head == HeadKind::kCategorical),
                 "policy: the head does not fit the action space");
}

void EnginePolicy::SetSharedParameters(const float* theta) {
  shared_ = theta;
  per_task_.clear();
}

void EnginePolicy::SetTaskParameters(std::vector<const float*> per_task) {
  shared_ = nullptr;
  per_task_ = std::move(per_task);
}

void EnginePolicy::SetContexts(std::span<const float> contexts) {
  contexts_.assign(contexts.begin(), contexts.end());
}

void EnginePolicy::SetRowTasks(std::span<const int32_t> row_task) {
  row_task_.assign(row_task.begin(), row_task.end());
}

void EnginePolicy::Act(std::span<const std::byte> observations, int batch, env::ActMode mode,
                       env::ActionBatch actions) {
  const int64_t rows = batch, out_dim = layout_.out_dim(), ctx = layout_.spec().context_dim;
  NEUROMOD_CHECK(static_cast<int64_t>(row_task_.size()) == rows, "policy: ", row_task_.size(),
                 " row tasks for ", rows, " rows");
  obs_.resize(static_cast<size_t>(rows * encoder_.obs_dim()));
  encoder_.Encode(observations, batch, 0, obs_.data());
  // Groups of consecutive rows of one task.
  group_end_.clear();
  group_contexts_.clear();
  for (int64_t r = 0; r < rows; ++r) {
    const bool last = r + 1 == rows || row_task_[static_cast<size_t>(r + 1)] != row_task_[r];
    if (!last) continue;
    group_end_.push_back(r + 1);
    const auto task = static_cast<size_t>(row_task_[static_cast<size_t>(r)]);
    if (ctx > 0) {
      NEUROMOD_CHECK((task + 1) * static_cast<size_t>(ctx) <= contexts_.size(),
                     "policy: no context for task ", task);
      group_contexts_.insert(group_contexts_.end(), contexts_.begin() + task * ctx,
                             contexts_.begin() + (task + 1) * ctx);
    }
  }
  out_.resize(static_cast<size_t>(rows * out_dim));
  const float* theta_for_sampling = shared_;
  if (shared_ != nullptr) {
    engine_.ForwardGroups(shared_, ctx > 0 ? group_contexts_.data() : nullptr, group_end_,
                          obs_.data(), rows, act_);
    std::memcpy(out_.data(), act_.out.data(), sizeof(float) * out_.size());
  } else {
    int64_t begin = 0;
    for (size_t g = 0; g < group_end_.size(); ++g) {
      const auto task = static_cast<size_t>(row_task_[static_cast<size_t>(begin)]);
      NEUROMOD_CHECK(task < per_task_.size(), "policy: no parameters for task ", task);
      const int64_t n = group_end_[g] - begin;
      engine_.Forward(per_task_[task], ctx > 0 ? group_contexts_.data() + g * ctx : nullptr,
                      obs_.data() + begin * encoder_.obs_dim(), n, act_);
      std::memcpy(out_.data() + begin * out_dim, act_.out.data(), sizeof(float) * n * out_dim);
      begin = group_end_[g];
    }
  }
  const int64_t values = head_.action_values();
  actions_.resize(static_cast<size_t>(rows * values));
  if (mode == env::ActMode::kGreedy) {
    head_.Greedy(out_.data(), rows, actions_.data());
  } else if (shared_ != nullptr || !head_.gaussian()) {
    head_.Sample(out_.data(), rows, theta_for_sampling, rng_, actions_.data());
  } else {
    // Per-task parameters: each row's log-std comes from its task's θ'.
    for (int64_t r = 0; r < rows; ++r) {
      head_.Sample(out_.data() + r * out_dim, 1, per_task_[row_task_[static_cast<size_t>(r)]], rng_,
                   actions_.data() + r * values);
    }
  }
  if (action_space_.is_discrete()) {
    NEUROMOD_CHECK(static_cast<int64_t>(actions.discrete.size()) >= rows, "policy: action buffer");
    for (int64_t r = 0; r < rows; ++r) {
      actions.discrete[static_cast<size_t>(r)] = static_cast<int64_t>(actions_[r]);
    }
  } else {
    NEUROMOD_CHECK(static_cast<int64_t>(actions.continuous.size()) >= rows * values,
                   "policy: action buffer");
    std::memcpy(actions.continuous.data(), actions_.data(), sizeof(float) * actions_.size());
  }
}

}  // namespace neuromod::metarl
