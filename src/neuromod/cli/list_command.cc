#include <iostream>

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
  for (const auto& [name, kind] : experiment::ExperimentKindRegistry::Global().entries()) {
    if (!kind.catalog) continue;
    for (const auto& entry : kind.catalog()) {
      std::cout << entry.label << " " << entry.name << " — " << entry.summary << "\n";
    }
  }
  for (const auto& [name, type] : experiment::ExperimentRegistry::Global().entries()) {
    std::cout << "experiment " << name << " — " << type.summary << "\n";
  }
  return 0;
}

}  // namespace neuromod::cli
