#include "neuromod/core/config.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "neuromod/core/strings.h"

namespace neuromod {

Check<std::string> OneOf(std::vector<std::string> allowed) {
  return [allowed](const std::string& v) -> std::optional<std::string> {
    if (std::find(allowed.begin(), allowed.end(), v) != allowed.end()) return std::nullopt;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    return "one of: " + list;
  };
}

namespace internal {

std::vector<std::string> SplitPath(const std::string& path) { return Split(path, '.'); }

std::string JoinPath(const std::vector<std::string>& parts, size_t count) {
  std::string out;
  for (size_t i = 0; i < count && i < parts.size(); ++i) out += (i ? "." : "") + parts[i];
  return out;
}

const Json* Find(const Json& tree, const std::vector<std::string>& parts) {
  const Json* node = &tree;
  for (const auto& p : parts) {
    if (!node->is_object()) return nullptr;
    auto it = node->find(p);
    if (it == node->end()) return nullptr;
    node = &*it;
  }
  return node;
}

void Assign(Json& tree, const std::vector<std::string>& parts, Json value) {
  Json* node = &tree;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!node->is_object()) *node = Json::object();
    node = &(*node)[parts[i]];
  }
  if (!node->is_object()) *node = Json::object();
  (*node)[parts.back()] = std::move(value);
}

std::string ValueText(const Json& value) {
  if (value.is_number_float() && !std::isfinite(value.get<double>())) {
    const double d = value.get<double>();
    return std::isnan(d) ? "nan" : (d > 0 ? "inf" : "-inf");
  }
  return value.dump();
}

std::string TypeName(const Json& value) {
  if (value.is_boolean()) return "a boolean";
  if (value.is_number_integer() || value.is_number_unsigned()) return "an integer";
  if (value.is_number()) return "a number";
  if (value.is_string()) return "a string";
  if (value.is_array()) return "a list";
  if (value.is_object()) return "a mapping";
  return "null";
}

namespace {
void Walk(const Json& node, std::vector<std::string>& path,
          const std::vector<std::vector<std::string>>& known, const std::string& prefix) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    path.push_back(it.key());
    bool is_leaf = false;
    bool is_prefix = false;
    for (const auto& k : known) {
      if (k.size() < path.size()) continue;
      if (!std::equal(path.begin(), path.end(), k.begin())) continue;
      (k.size() == path.size() ? is_leaf : is_prefix) = true;
    }
    if (!is_leaf && !is_prefix) {
      // List the valid keys at this level.
      std::set<std::string> valid;
      for (const auto& k : known) {
        if (k.size() < path.size()) continue;
        if (!std::equal(path.begin(), path.end() - 1, k.begin())) continue;
        valid.insert(k[path.size() - 1]);
      }
      std::string list;
      for (const auto& v : valid) list += (list.empty() ? "" : ", ") + v;
      const std::string level = JoinPath(path, path.size() - 1);
      throw ConfigError(Concat("unknown config key '", prefix, JoinPath(path, path.size()),
                               "'; valid keys", level.empty() && prefix.empty() ? "" : " under '",
                               level.empty() && prefix.empty() ? "" : prefix + level,
                               level.empty() && prefix.empty() ? "" : "'", ": ", list));
    }
    if (!is_leaf && it.value().is_object()) Walk(it.value(), path, known, prefix);
    if (!is_leaf && !it.value().is_object() && !it.value().is_null()) {
      // A section (e.g. graph_shape, whose keys are graph_shape.depth, ...) given a scalar or a
      // list: nothing would read it, so it is an error, not a silently ignored value.
      std::set<std::string> valid;
      for (const auto& k : known) {
        if (k.size() > path.size() && std::equal(path.begin(), path.end(), k.begin())) {
          valid.insert(k[path.size()]);
        }
      }
      std::string list;
      for (const auto& v : valid) list += (list.empty() ? "" : ", ") + v;
      throw ConfigError(Concat("config key '", prefix, JoinPath(path, path.size()), "': value ",
                               ValueText(it.value()), " is ", TypeName(it.value()),
                               "; expected a mapping with keys: ", list));
    }
    path.pop_back();
  }
}
}  // namespace

void RejectUnknownKeys(const Json& tree, const std::vector<std::string>& known_paths,
                       const std::string& prefix) {
  std::vector<std::vector<std::string>> known;
  known.reserve(known_paths.size());
  for (const auto& k : known_paths) known.push_back(SplitPath(k));
  std::vector<std::string> path;
  Walk(tree, path, known, prefix);
}

}  // namespace internal
}  // namespace neuromod
