#include "neuromod/systems/metarl/cavia/engine_policy.h"

#include <cstring>

#include "neuromod/core/error.h"
#include "neuromod/systems/metarl/engine/row_hash.h"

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

bool EnginePolicy::ForwardDistinct(int64_t rows) {
  const int64_t od = encoder_.obs_dim(), ctx = layout_.spec().context_dim,
                out_dim = layout_.out_dim();
  const auto groups = group_end_.size();
  // Groups with byte-equal contexts form one class (before adaptation every task's context is 0).
  class_of_group_.assign(groups, 0);
  class_group_.clear();
  for (size_t g = 0; g < groups; ++g) {
    int32_t c = -1;
    for (size_t k = 0; k < class_group_.size() && ctx > 0; ++k) {
      if (SameFloats(group_contexts_.data() + class_group_[k] * ctx,
                     group_contexts_.data() + g * ctx, ctx)) {
        c = static_cast<int32_t>(k);
        break;
      }
    }
    if (c < 0 && (ctx > 0 || class_group_.empty())) {
      c = static_cast<int32_t>(class_group_.size());
      class_group_.push_back(g);
    }
    class_of_group_[g] = c < 0 ? 0 : c;
  }
  const size_t classes = class_group_.size();
  class_rows_.resize(classes);
  for (auto& v : class_rows_) v.clear();
  row_class_.resize(static_cast<size_t>(rows));
  row_slot_.resize(static_cast<size_t>(rows));
  seen_.clear();
  int64_t distinct = 0;
  size_t g = 0;
  for (int64_t r = 0; r < rows; ++r) {
    while (r >= group_end_[g]) ++g;
    const int32_t c = class_of_group_[g];
    const float* o = obs_.data() + r * od;
    const uint64_t h = HashFloats(kRowHashSeed ^ static_cast<uint64_t>(c), o, od);
    int64_t slot = -1;
    for (auto [it, last] = seen_.equal_range(h); it != last; ++it) {
      const int64_t rep = it->second;
      if (row_class_[static_cast<size_t>(rep)] == c && SameFloats(obs_.data() + rep * od, o, od)) {
        slot = row_slot_[static_cast<size_t>(rep)];
        break;
      }
    }
    if (slot < 0) {
      slot = static_cast<int64_t>(class_rows_[static_cast<size_t>(c)].size());
      class_rows_[static_cast<size_t>(c)].push_back(r);
      seen_.emplace(h, r);
      ++distinct;
    }
    row_class_[static_cast<size_t>(r)] = c;
    row_slot_[static_cast<size_t>(r)] = slot;
  }
  if (10 * distinct > 9 * rows) return false;  // too few repeats to pay for the gather
  // The distinct rows, class after class, each class with its context.
  unique_obs_.resize(static_cast<size_t>(distinct * od));
  unique_contexts_.resize(classes * static_cast<size_t>(ctx));
  unique_end_.clear();
  class_offset_.resize(classes);
  int64_t k = 0;
  for (size_t c = 0; c < classes; ++c) {
    class_offset_[c] = k;
    for (int64_t r : class_rows_[c]) {
      std::memcpy(unique_obs_.data() + k * od, obs_.data() + r * od, sizeof(float) * od);
      ++k;
    }
    unique_end_.push_back(k);
    if (ctx > 0) {
      std::memcpy(unique_contexts_.data() + c * ctx, group_contexts_.data() + class_group_[c] * ctx,
                  sizeof(float) * ctx);
    }
  }
  engine_.ForwardGroups(shared_, ctx > 0 ? unique_contexts_.data() : nullptr, unique_end_,
                        unique_obs_.data(), distinct, act_);
  for (int64_t r = 0; r < rows; ++r) {
    const int64_t u = class_offset_[static_cast<size_t>(row_class_[static_cast<size_t>(r)])] +
                      row_slot_[static_cast<size_t>(r)];
    std::memcpy(out_.data() + r * out_dim, act_.out.data() + u * out_dim, sizeof(float) * out_dim);
  }
  return true;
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
    if (!ForwardDistinct(rows)) {
      engine_.ForwardGroups(shared_, ctx > 0 ? group_contexts_.data() : nullptr, group_end_,
                            obs_.data(), rows, act_);
      std::memcpy(out_.data(), act_.out.data(), sizeof(float) * out_.size());
    }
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
