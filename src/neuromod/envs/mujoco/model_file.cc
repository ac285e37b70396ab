#include "neuromod/envs/mujoco/model_file.h"

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "neuromod/core/error.h"

namespace neuromod::envs::mujoco {

std::string FindConfigFile(const std::string& relative) {
  namespace fs = std::filesystem;
  std::vector<std::string> roots;
  if (const char* env = std::getenv("NEUROMOD_CONFIG_DIR")) roots.emplace_back(env);
  roots.emplace_back(NEUROMOD_SOURCE_CONFIG_DIR);
  roots.emplace_back(NEUROMOD_INSTALL_CONFIG_DIR);
  std::string tried;
  for (const auto& root : roots) {
    const fs::path candidate = fs::path(root) / relative;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return candidate.string();
    tried += (tried.empty() ? "" : ", ") + candidate.string();
  }
  throw ConfigError(internal::Concat("model file '", relative, "' not found (looked in ", tried,
                                     "; set NEUROMOD_CONFIG_DIR to the configs directory)"));
}

}  // namespace neuromod::envs::mujoco
