#include "neuromod/env/environment.h"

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
      throw UsageError(internal::Concat("environment '", name(), "': action value ", v,
                                        " is not finite"));
    }
  }
}

nlohmann::json Environment::GetState() const {
  throw RuntimeFailure(internal::Concat("environment '", name(), "' cannot be checkpointed"));
}

void Environment::SetState(const nlohmann::json&) {
  throw RuntimeFailure(internal::Concat("environment '", name(), "' cannot be checkpointed"));
}

}  // namespace neuromod::env
