#include "neuromod/env/random_actions.h"

#include <algorithm>
#include <cmath>

namespace neuromod::env {

RandomActions::RandomActions(const Space& space, uint64_t seed) : space_(space), rng_(seed) {
  values_.resize(space.is_discrete() ? 0 : static_cast<size_t>(space.numel()));
}

Action RandomActions::Next() {
  if (space_.is_discrete()) {
    return Action::Discrete(static_cast<int64_t>(rng_.Below(static_cast<uint64_t>(space_.n))));
  }
  Draw(values_.data());
  return Action::Continuous(values_);
}

ActionBatch RandomActions::Fill(int n, std::vector<int64_t>& discrete,
                                std::vector<float>& continuous) {
  if (space_.is_discrete()) {
    discrete.resize(static_cast<size_t>(n));
    for (auto& a : discrete) a = Next().index;
    return {discrete, {}};
  }
  continuous.resize(static_cast<size_t>(n) * values_.size());
  for (int i = 0; i < n; ++i) Draw(continuous.data() + static_cast<size_t>(i) * values_.size());
  return {{}, continuous};
}

void RandomActions::Draw(float* out) {
  for (int64_t i = 0; i < space_.numel(); ++i) {
    const double lo = space_.low_at(i), hi = space_.high_at(i);
    const double v =
        std::isfinite(lo) && std::isfinite(hi) ? lo + (hi - lo) * rng_.Uniform() : rng_.Normal();
    out[i] = std::clamp(static_cast<float>(v), static_cast<float>(lo), static_cast<float>(hi));
  }
}

}  // namespace neuromod::env
