#include "neuromod/experiment/experiment.h"

#include <algorithm>
#include <string>
#include <vector>

#include "neuromod/core/strings.h"

namespace neuromod::experiment {

bool RunResults::all_completed() const {
  return std::all_of(runs.begin(), runs.end(),
                     [](const RunOutcomeLine& r) { return r.status == RunStatus::kCompleted; });
}

bool RunResults::any_interrupted() const {
  return std::any_of(runs.begin(), runs.end(),
                     [](const RunOutcomeLine& r) { return r.status == RunStatus::kInterrupted; });
}

std::string ConfigRootOf(const Json& tree) {
  return tree.is_object() && tree.contains("_config_root") ? tree["_config_root"].get<std::string>()
                                                           : ".";
}

std::vector<std::string> NetworkKeyChanges(const std::vector<std::string>& differences,
                                           const std::vector<std::string>& patterns) {
  std::vector<std::string> out;
  for (const auto& d : differences) {
    const auto key = Split(d, '.');
    for (const auto& p : patterns) {
      const auto pattern = Split(p, '.');
      bool match = true;
      for (size_t i = 0; i < std::min(key.size(), pattern.size()) && match; ++i) {
        match = pattern[i] == "*" || pattern[i] == key[i];
      }
      if (match) {
        out.push_back(d);
        break;
      }
    }
  }
  return out;
}

}  // namespace neuromod::experiment
