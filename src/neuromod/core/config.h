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

#include <cmath>
#include <functional>
#include <limits>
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

// Text of a value for messages: like dump(), but non-finite numbers as inf/-inf/nan.
std::string ValueText(const Json& value);

// Converts `j` to F. Returns std::nullopt on success, else what was expected instead (used in
// the message "config key 'k': value V is <type>; expected <this>"). Integers must fit F (no
// silent wrap-around); floating-point values must be finite.
template <class F>
std::optional<std::string> Convert(const Json& j, F& out) {
  if constexpr (std::is_same_v<F, Json>) {
    out = j;  // free-form subtree, validated by whoever consumes it
  } else if constexpr (std::is_same_v<F, bool>) {
    if (!j.is_boolean()) return "a boolean";
    out = j.get<bool>();
  } else if constexpr (std::is_integral_v<F>) {
    const std::string expected = Concat("an integer in [", std::numeric_limits<F>::min(), ", ",
                                        std::numeric_limits<F>::max(), "]");
    if (j.is_number_unsigned()) {
      const auto v = j.get<uint64_t>();
      if (v > static_cast<uint64_t>(std::numeric_limits<F>::max())) return expected;
      out = static_cast<F>(v);
    } else if (j.is_number_integer()) {
      const auto v = j.get<int64_t>();
      if constexpr (std::is_signed_v<F>) {
        if (v < static_cast<int64_t>(std::numeric_limits<F>::min()) ||
            v > static_cast<int64_t>(std::numeric_limits<F>::max())) {
          return expected;
        }
      } else {
        if (v < 0 || static_cast<uint64_t>(v) > std::numeric_limits<F>::max()) return expected;
      }
      out = static_cast<F>(v);
    } else if (j.is_number_float()) {
      const double d = j.get<double>();
      // Whole numbers written as 1e6 are integers; the range check happens in double.
      if (!std::isfinite(d) || d != std::floor(d) ||
          d < static_cast<double>(std::numeric_limits<F>::min()) ||
          d >= 2.0 * static_cast<double>(std::numeric_limits<F>::max() / 2 + 1)) {
        return expected;
      }
      out = static_cast<F>(d);
    } else {
      return expected;
    }
  } else if constexpr (std::is_floating_point_v<F>) {
    if (!j.is_number()) return "a number";
    const double d = j.get<double>();
    if (!std::isfinite(d)) return "a finite number";
    out = static_cast<F>(d);
  } else if constexpr (std::is_same_v<F, std::string>) {
    if (!j.is_string()) return "a string";
    out = j.get<std::string>();
  } else {  // std::vector<element>
    if (!j.is_array()) return "a list";
    F result;
    for (const auto& item : j) {
      typename F::value_type element{};
      if (auto expected = Convert(item, element)) return "a list of " + *expected;
      result.push_back(element);
    }
    out = std::move(result);
  }
  return std::nullopt;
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
      if (auto expected = internal::Convert(*node, value)) {
        throw ConfigError(internal::Concat("config key '", key, "': value ",
                                           internal::ValueText(*node), " is ",
                                           internal::TypeName(*node), "; expected ", *expected));
      }
      if (check) {
        if (auto allowed = check(value)) {
          throw ConfigError(internal::Concat("config key '", key, "': value ",
                                             internal::ValueText(*node),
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
