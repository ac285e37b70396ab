#include "neuromod/evolution/features.h"

#include <algorithm>
#include <cmath>

#include "neuromod/core/error.h"

namespace neuromod::evolution {

void LatentToInput(std::span<const float> latent, std::span<float> input) {
  NEUROMOD_CHECK(latent.size() == input.size(), "latent of ", latent.size(), " for ", input.size(),
                 " inputs");
  constexpr float kEps = 1e-5f;
  float max = -INFINITY;
  for (size_t i = 0; i < latent.size(); ++i) {
    input[i] = latent[i] == 0.0f ? kEps : latent[i];
    max = std::max(max, input[i]);
  }
  // numpy: a float32 maximum plus the Python float 1e−5 is a float64, cast back to float32 when it
  // divides the float32 array (value-based casting).
  const auto scale = static_cast<float>(static_cast<double>(max) + 1e-5);
  for (float& x : input) {
    const float z = x / scale;
    const float logit = std::log(z / (1.0f - z));
    x = logit > 1.0f ? 1.0f : (logit <= 0.0f ? 0.0f : logit);
  }
}

ObservationBuffer::ObservationBuffer(int64_t capacity) {
  if (capacity < 1) {
    throw UsageError(internal::Concat("observation buffer: capacity ", capacity, " must be >= 1"));
  }
  slots_.assign(static_cast<size_t>(capacity), 0);
}

void ObservationBuffer::Push(std::span<const uint16_t> ids) {
  const auto cap = static_cast<int64_t>(slots_.size());
  for (uint16_t id : ids) {
    slots_[static_cast<size_t>(position_)] = id;
    position_ = (position_ + 1) % cap;
  }
  level_ = std::min(cap, level_ + static_cast<int64_t>(ids.size()));
}

void ObservationBuffer::SampleIds(int batch, Rng& rng, std::vector<uint16_t>& ids) const {
  ids.clear();
  if (level_ == 0) return;
  const auto k = std::min<int64_t>(batch, level_);
  // Floyd's algorithm: k distinct slots uniform over [0, level).
  std::vector<int64_t> chosen;
  chosen.reserve(static_cast<size_t>(k));
  for (int64_t j = level_ - k; j < level_; ++j) {
    const auto t = static_cast<int64_t>(rng.Below(static_cast<uint64_t>(j + 1)));
    const bool seen = std::find(chosen.begin(), chosen.end(), t) != chosen.end();
    chosen.push_back(seen ? j : t);
  }
  for (int64_t slot : chosen) ids.push_back(slots_[static_cast<size_t>(slot)]);
}

void ObservationBuffer::Restore(std::vector<uint16_t> slots, int64_t position, int64_t level) {
  if (slots.size() != slots_.size() || position < 0 || position >= capacity() || level < 0 ||
      level > capacity()) {
    throw UsageError("observation buffer: inconsistent checkpoint");
  }
  slots_ = std::move(slots);
  position_ = position;
  level_ = level;
}

}  // namespace neuromod::evolution
