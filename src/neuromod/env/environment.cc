#include "neuromod/env/environment.h"

#include <algorithm>
#include <cmath>

#include "neuromod/core/error.h"

namespace neuromod::env {

void Environment::ValidateAction(const Action& action) const {
  const Space& space = action_space();
  if (space.is_discrete()) {
    if (action.index < 0 || action.index >= space.n) {
      throw UsageError(internal::Concat("environment '", name(), "': action ", action.index,
                                        " is out of range; valid actions are 0..", space.n - 1));
    }
    return;
  }
  if (static_cast<int64_t>(action.values.size()) != space.numel()) {
    throw UsageError(internal::Concat("environment '", name(), "': action has ",
                                      action.values.size(), " values; expected ", space.numel()));
  }
  for (float v : action.values) {
    if (!std::isfinite(v)) {
      throw UsageError(
          internal::Concat("environment '", name(), "': action value ", v, " is not finite"));
    }
  }
}

std::vector<RgbImage> Environment::RenderImages() const {
  std::vector<RgbImage> images;
  const Space& space = observation_space();
  for (const auto& o : DistinctObservations()) {
    RgbImage img;
    img.label = o.label;
    const size_t count = o.pixels.empty() ? o.values.size() : o.pixels.size();
    if (space.shape.size() == 2 && static_cast<int64_t>(count) == space.numel()) {
      img.height = static_cast<int>(space.shape[0]);
      img.width = static_cast<int>(space.shape[1]);
    } else {
      img.height = 1;
      img.width = static_cast<int>(count);
    }
    img.rgb.resize(count * 3);
    const double lo = space.min_low(), hi = space.max_high();
    const bool finite = std::isfinite(lo) && std::isfinite(hi) && hi > lo;
    const double scale = finite ? 255.0 / (hi - lo) : 1.0;
    for (size_t i = 0; i < count; ++i) {
      const double v = o.pixels.empty() ? (o.values[i] - (finite ? lo : 0.0)) * scale : o.pixels[i];
      const auto byte = static_cast<uint8_t>(std::clamp(v, 0.0, 255.0));
      img.rgb[3 * i] = img.rgb[3 * i + 1] = img.rgb[3 * i + 2] = byte;
    }
    images.push_back(std::move(img));
  }
  return images;
}

nlohmann::json Environment::GetState() const {
  throw RuntimeFailure(internal::Concat("environment '", name(), "' cannot be checkpointed"));
}

void Environment::SetState(const nlohmann::json&) {
  throw RuntimeFailure(internal::Concat("environment '", name(), "' cannot be checkpointed"));
}

}  // namespace neuromod::env
