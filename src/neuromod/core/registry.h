// Self-registration of named components (environments, methods, experiments), after OpenSpiel's
// GameRegisterer: each component's .cc defines a static registrar in an anonymous namespace, and
// the registry's map lives in a function-local static so registration order does not matter.
// The library is a shared object built from object files, so every registrar is linked in.
#ifndef NEUROMOD_CORE_REGISTRY_H_
#define NEUROMOD_CORE_REGISTRY_H_

#include <map>
#include <string>
#include <vector>

#include "neuromod/core/error.h"

namespace neuromod {

// `Entry` must have a `std::string name` and a `std::string summary`.
template <class Entry>
class Registry {
 public:
  static Registry& Global() {
    static Registry* registry = new Registry();  // never destroyed: safe at exit
    return *registry;
  }

  void Register(Entry entry) {
    const std::string name = entry.name;
    NEUROMOD_CHECK(!entries_.contains(name), "duplicate registration of '", name, "'");
    entries_.emplace(name, std::move(entry));
  }

  bool Contains(const std::string& name) const { return entries_.contains(name); }

  // Throws UsageError listing the registered names if `name` is unknown.
  const Entry& Get(const std::string& name, const std::string& kind) const {
    auto it = entries_.find(name);
    if (it == entries_.end()) {
      std::string list;
      for (const auto& [n, e] : entries_) list += (list.empty() ? "" : ", ") + n;
      throw UsageError("unknown " + kind + " '" + name + "'; registered: " + list);
    }
    return it->second;
  }

  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const auto& [n, e] : entries_) names.push_back(n);
    return names;
  }
  const std::map<std::string, Entry>& entries() const { return entries_; }

 private:
  std::map<std::string, Entry> entries_;
};

}  // namespace neuromod

#define NEUROMOD_CONCAT_INNER(a, b) a##b
#define NEUROMOD_CONCAT(a, b) NEUROMOD_CONCAT_INNER(a, b)

#endif  // NEUROMOD_CORE_REGISTRY_H_
