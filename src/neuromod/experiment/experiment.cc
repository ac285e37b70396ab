#include "neuromod/experiment/experiment.h"

#include <algorithm>

namespace neuromod::experiment {

bool RunResults::all_completed() const {
  return std::all_of(runs.begin(), runs.end(),
                     [](const RunOutcomeLine& r) { return r.status == RunStatus::kCompleted; });
}

bool RunResults::any_interrupted() const {
  return std::any_of(runs.begin(), runs.end(),
                     [](const RunOutcomeLine& r) { return r.status == RunStatus::kInterrupted; });
}

}  // namespace neuromod::experiment
