// One configuration system for the CLI, tests and benchmarks.
//
// A component declares its options as a plain struct with defaults plus a `Schema<T>` that binds
// dotted key paths to the struct's members, with a one-line help text and an allowed-values check:
//
//   struct CTGraphOptions { int depth = 3; ... };
//   const Schema<CTGraphOptions>& CTGraphSchema() {
//     static const auto* s = &(new Schema<CTGraphOptions>)
//         ->Add("graph_shape.depth", &CTGraphOptions::depth, "tree depth", AtLeast(1));
//     return *s;
//   }
//
// A config tree (nlohmann::json, read from YAML by config_io.h, with `--set a.b=c` overrides
// applied) is then parsed with `schema.Parse(tree)`: missing keys take their defaults, unknown keys
// are rejected with the list of valid keys at that level, and wrong types or disallowed values
// throw ConfigError naming the key, the value and what is allowed. `schema.ToJson(value)` writes
// the fully resolved config back out. Sections nest other schemas (an experiment holds an env).
#ifndef NEUROMOD_CORE_CONFIG_H_
#define NEUROMOD_CORE_CONFIG_H_

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "neuromod/core/error.h"

namespace neuromod {

using Json = nlohmann::json;

// Returns std::nullopt if the value is allowed, otherwise a description of what is allowed.
template <class F>
using Check = std::function<std::optional<std::string>(const F&)>;

template <class F>
Check<F> AtLeast(F lo) {
  return [lo](const F& v) -> std::optional<std::string> {
    if (v >= lo) return std::nullopt;
    return internal::Concat("a value >= ", lo);
  };
}
template <class F>
Check<F> InRange(F lo, F hi) {
  return [lo, hi](const F& v) -> std::optional<std::string> {
    if (v >= lo && v <= hi) return std::nullopt;
    return internal::Concat("a value in [", lo, ", ", hi, "]");
  };
}
// Half-open [lo, hi).
template <class F>
Check<F> InHalfOpen(F lo, F hi) {
  return [lo, hi](const F& v) -> std::optional<std::string> {
    if (v >= lo && v < hi) return std::nullopt;
    return internal::Concat("a value in [", lo, ", ", hi, ")");
  };
}
Check<std::string> OneOf(std::vector<std::string> allowed);

namespace internal {
// Splits "a.b.c" into {"a","b","c"}.
std::vector<std::string> SplitPath(const std::string& path);
std::string JoinPath(const std::vector<std::string>& parts, size_t count);
const Json* Find(const Json& tree, const std::vector<std::string>& parts);
void Assign(Json& tree, const std::vector<std::string>& parts, Json value);
std::string TypeName(const Json& value);
// Rejects keys in `tree` that are not a (prefix of a) known key path.
void RejectUnknownKeys(const Json& tree, const std::vector<std::string>& known_paths,
                       const std::string& prefix);

template <class F>
constexpr const char* ExpectedType() {
  if constexpr (std::is_same_v<F, Json>)
    return "any value";
  else if constexpr (std::is_same_v<F, bool>)
    return "a boolean";
  else if constexpr (std::is_integral_v<F>)
    return "an integer";
  else if constexpr (std::is_floating_point_v<F>)
    return "a number";
  else if constexpr (std::is_same_v<F, std::string>)
    return "a string";
  else
    return "a list";
}

template <class F>
bool Convert(const Json& j, F& out) {
  if constexpr (std::is_same_v<F, Json>) {
    out = j;  // free-form subtree, validated by whoever consumes it
  } else if constexpr (std::is_same_v<F, bool>) {
    if (!j.is_boolean()) return false;
    out = j.get<bool>();
  } else if constexpr (std::is_integral_v<F>) {
    if (j.is_number_integer() || j.is_number_unsigned()) {
      out = j.get<F>();
    } else if (j.is_number_float()) {
      const double d = j.get<double>();
      if (d != static_cast<double>(static_cast<long long>(d))) return false;
      out = static_cast<F>(d);
    } else {
      return false;
    }
  } else if constexpr (std::is_floating_point_v<F>) {
    if (!j.is_number()) return false;
    out = j.get<F>();
  } else if constexpr (std::is_same_v<F, std::string>) {
    if (!j.is_string()) return false;
    out = j.get<std::string>();
  } else {  // std::vector<element>
    if (!j.is_array()) return false;
    F result;
    for (const auto& item : j) {
      typename F::value_type element{};
      if (!Convert(item, element)) return false;
      result.push_back(element);
    }
    out = std::move(result);
  }
  return true;
}
}  // namespace internal

template <class T>
class Schema {
 public:
  struct Field {
    std::string path;
    std::string help;
    // Reads the field from a tree (defaults when absent) and validates it.
    std::function<void(const Json& tree, T& out, const std::string& prefix)> read;
    std::function<void(const T& in, Json& tree)> write;
    // Non-empty for sections: the nested schema's key paths, relative to `path`.
    std::function<std::vector<std::string>()> sub_keys;
  };

  // Binds key `path` to `member`. `check` (optional) restricts allowed values.
  template <class F>
  Schema& Add(const std::string& path, F T::*member, std::string help, Check<F> check = {}) {
    auto parts = internal::SplitPath(path);
    Field f;
    f.path = path;
    f.help = std::move(help);
    f.read = [parts, path, member, check](const Json& tree, T& out, const std::string& prefix) {
      const Json* node = internal::Find(tree, parts);
      if (node == nullptr || node->is_null()) return;  // keep the default
      F value{};
      const std::string key = prefix + path;
      if (!internal::Convert(*node, value)) {
        throw ConfigError(internal::Concat("config key '", key, "': value ", node->dump(), " is ",
                                           internal::TypeName(*node), "; expected ",
                                           internal::ExpectedType<F>()));
      }
      if (check) {
        if (auto allowed = check(value)) {
          throw ConfigError(internal::Concat("config key '", key, "': value ", node->dump(),
                                             " is not allowed; expected ", *allowed));
        }
      }
      out.*member = std::move(value);
    };
    f.write = [parts, member](const T& in, Json& tree) {
      internal::Assign(tree, parts, Json(in.*member));
    };
    fields_.push_back(std::move(f));
    return *this;
  }

  // Binds a nested section (another component's schema) at `path`.
  template <class U>
  Schema& AddSection(const std::string& path, U T::*member, const Schema<U>& sub,
                     std::string help) {
    auto parts = internal::SplitPath(path);
    Field f;
    f.path = path;
    f.help = std::move(help);
    f.read = [parts, path, member, &sub](const Json& tree, T& out, const std::string& prefix) {
      const Json* node = internal::Find(tree, parts);
      if (node == nullptr || node->is_null()) return;
      out.*member = sub.Parse(*node, prefix + path + ".");
    };
    f.write = [parts, member, &sub](const T& in, Json& tree) {
      internal::Assign(tree, parts, sub.ToJson(in.*member));
    };
    f.sub_keys = [&sub]() { return sub.Keys(); };
    fields_.push_back(std::move(f));
    return *this;
  }

  // Adds a cross-field validation run after all fields are read (e.g. ranges that must not
  // overlap). It throws ConfigError itself.
  Schema& Validate(std::function<void(const T&, const std::string& prefix)> validator) {
    validators_.push_back(std::move(validator));
    return *this;
  }

  T Parse(const Json& tree, const std::string& prefix = "") const {
    return Parse(tree, T{}, prefix);
  }

  // Parses on top of `base` (keys absent from `tree` keep base's values).
  T Parse(const Json& tree, T base, const std::string& prefix = "") const {
    if (!tree.is_null() && !tree.is_object()) {
      throw ConfigError(internal::Concat("config section '", prefix.empty() ? "<root>" : prefix,
                                         "' must be a mapping, got ", tree.dump()));
    }
    if (tree.is_object()) internal::RejectUnknownKeys(tree, Keys(), prefix);
    for (const auto& f : fields_) f.read(tree, base, prefix);
    for (const auto& v : validators_) v(base, prefix);
    return base;
  }

  Json ToJson(const T& value) const {
    Json tree = Json::object();
    for (const auto& f : fields_) f.write(value, tree);
    return tree;
  }

  // Every leaf key path, sections expanded.
  std::vector<std::string> Keys() const {
    std::vector<std::string> keys;
    for (const auto& f : fields_) {
      if (f.sub_keys) {
        for (const auto& k : f.sub_keys()) keys.push_back(f.path + "." + k);
      } else {
        keys.push_back(f.path);
      }
    }
    return keys;
  }

  const std::vector<Field>& fields() const { return fields_; }

 private:
  std::vector<Field> fields_;
  std::vector<std::function<void(const T&, const std::string&)>> validators_;
};

}  // namespace neuromod

#endif  // NEUROMOD_CORE_CONFIG_H_
