// Reading and writing configuration trees: YAML files, `--set key.path=value` overrides, and the
// fully resolved config written back as YAML. See config.h for how trees are validated.
#ifndef NEUROMOD_CORE_CONFIG_IO_H_
#define NEUROMOD_CORE_CONFIG_IO_H_

#include <string>
#include <vector>

#include "neuromod/core/config.h"

namespace neuromod {

// Parses YAML text into a tree. Scalars become booleans, integers, numbers or strings as YAML 1.2
// core schema reads them. Throws ConfigError (naming `source`) on malformed input.
Json ParseYaml(const std::string& text, const std::string& source = "<string>");
// Reads a YAML (or JSON, a YAML subset) file. Throws ConfigError if it cannot be read or parsed.
Json LoadYamlFile(const std::string& path);
// Emits a tree as block-style YAML.
std::string ToYaml(const Json& tree);

// Applies one "a.b.c=value" override; the value is parsed as a YAML scalar or flow sequence, so
// `--set env.depth=3` gives an integer and `--set ranges=[2,2]` a list.
void ApplyOverride(Json& tree, const std::string& assignment);
void ApplyOverrides(Json& tree, const std::vector<std::string>& assignments);

// Deep-merges `overlay` into `base` (objects merge key by key; other values replace).
void MergeInto(Json& base, const Json& overlay);

}  // namespace neuromod

#endif  // NEUROMOD_CORE_CONFIG_IO_H_
