#include "neuromod/experiment/experiment.h"

#include <algorithm>
#include <string>
#include <vector>

namespace neuromod::experiment {

bool RunResults::all_completed() const {
  return std::all_of(runs.begin(), runs.end(),
                     [](const RunOutcomeLine& r) { return r.status == RunStatus::kCompleted; });
}

bool RunResults::any_interrupted() const {
  return std::any_of(runs.begin(), runs.end(),
                     [](const RunOutcomeLine& r) { return r.status == RunStatus::kInterrupted; });
}

namespace {
std::vector<std::string> Parts(const std::string& path) {
  std::vector<std::string> out;
  size_t begin = 0;
  while (true) {
    const size_t dot = path.find('.', begin);
    out.push_back(path.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin));
    if (dot == std::string::npos) return out;
    begin = dot + 1;
  }
}
}  // namespace

std::vector<std::string> NetworkKeyChanges(const std::vector<std::string>& differences,
                                           const std::vector<std::string>& patterns) {
  std::vector<std::string> out;
  for (const auto& d : differences) {
    const auto key = Parts(d);
    for (const auto& p : patterns) {
      const auto pattern = Parts(p);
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
