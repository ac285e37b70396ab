#include <algorithm>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "neuromod/cli/cli_util.h"
#include "neuromod/cli/commands.h"
#include "neuromod/env/registry.h"
#include "neuromod/experiment/experiment.h"
#include "neuromod/lifelong/agent.h"

namespace neuromod::cli {

int ListCommand(const Args& args) {
  CLI::App app(
      "Lists registered environments, methods and experiments, one per line: "
      "kind name - summary.",
      "list");
  if (int code = ParseOrExitCode(app, args); code >= 0) return code;
  for (const auto& [name, type] : env::EnvironmentRegistry::Global().entries()) {
    std::cout << "environment " << name << " — " << type.summary << "\n";
  }
  for (const auto& [name, type] : lifelong::MethodRegistry::Global().entries()) {
    std::cout << "method " << name << " — " << type.summary << "\n";
  }
  // Catalog entries (e.g. the policies spn/npn) that several experiment kinds define share one
  // line, each kind's meaning tagged with the kind, so that every line names a distinct thing.
  struct Meanings {
    std::string label, name;
    std::vector<std::pair<std::string, std::string>> by_kind;  // (kind, summary)
  };
  std::vector<Meanings> catalog;
  for (const auto& [kind_name, kind] : experiment::ExperimentKindRegistry::Global().entries()) {
    if (!kind.catalog) continue;
    for (const auto& entry : kind.catalog()) {
      auto it = std::find_if(catalog.begin(), catalog.end(), [&](const Meanings& m) {
        return m.label == entry.label && m.name == entry.name;
      });
      if (it == catalog.end()) it = catalog.insert(catalog.end(), {entry.label, entry.name, {}});
      it->by_kind.emplace_back(kind_name, entry.summary);
    }
  }
  for (const auto& m : catalog) {
    std::cout << m.label << " " << m.name << " — ";
    if (m.by_kind.size() == 1) {
      std::cout << m.by_kind[0].second;
    } else {
      for (size_t k = 0; k < m.by_kind.size(); ++k) {
        std::cout << (k ? "; " : "") << "[" << m.by_kind[k].first << "] " << m.by_kind[k].second;
      }
    }
    std::cout << "\n";
  }
  for (const auto& [name, type] : experiment::ExperimentRegistry::Global().entries()) {
    std::cout << "experiment " << name << " — " << type.summary << "\n";
  }
  return 0;
}

}  // namespace neuromod::cli
