#include "neuromod/env/registry.h"

namespace neuromod::env {

std::unique_ptr<Environment> MakeEnvironment(const std::string& name, const Json& config) {
  return EnvironmentRegistry::Global().Get(name, "environment").factory(config);
}

}  // namespace neuromod::env
