#include "neuromod/core/config_io.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

namespace neuromod {
namespace {

// Limits on what one YAML text may hold, so hostile input — a cyclic alias, an alias "bomb",
// /dev/zero as a config file — fails with a ConfigError naming the file or the --set key instead
// of crashing or hanging. Real configs are a few kilobytes, a few levels deep, a few thousand
// values.
constexpr size_t kMaxYamlBytes = size_t{16} << 20;  // of text, and of scalars after expansion
constexpr int kMaxYamlDepth = 64;                   // nested lists/mappings
constexpr size_t kMaxYamlValues = size_t{1} << 20;  // values after expanding aliases

Json ScalarToJson(const YAML::Node& node) {
  const std::string& s = node.Scalar();
  if (node.Tag() == "!") return Json(s);  // quoted scalar stays a string
  static const std::regex kInt(R"([-+]?[0-9]+)");
  static const std::regex kFloat(R"([-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?)");
  if (s == "true" || s == "True" || s == "TRUE") return Json(true);
  if (s == "false" || s == "False" || s == "FALSE") return Json(false);
  if (s == "null" || s == "~" || s.empty()) return Json(nullptr);
  if (std::regex_match(s, kInt)) {
    try {
      return Json(std::stoll(s));
    } catch (const std::out_of_range&) {
    }
    try {
      if (s[0] != '-') return Json(static_cast<uint64_t>(std::stoull(s)));
    } catch (const std::out_of_range&) {
    }
    // Beyond 64 bits: kept as a (rounded) number, so integer keys reject it as out of range.
    return Json(std::strtod(s.c_str(), nullptr));
  }
  // strtod saturates to ±inf (1e400) or underflows towards 0 instead of throwing; float keys
  // then reject infinities by name.
  if (std::regex_match(s, kFloat)) return Json(std::strtod(s.c_str(), nullptr));
  if (s == ".inf" || s == "+.inf") return Json(INFINITY);
  if (s == "-.inf") return Json(-INFINITY);
  return Json(s);
}

// Offset of the first byte that is not part of well-formed UTF-8, or npos. (JSON output — every
// summary and checkpoint — needs valid UTF-8, so a name read from a config must be.)
size_t InvalidUtf8(const std::string& s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || (n == 2 && c < 0xC2) || i + n > s.size()) return i;
    uint32_t code = n == 1 ? c : c & (0x7F >> n);
    for (size_t k = 1; k < n; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d >> 6) != 0x2) return i;
      code = (code << 6) | (d & 0x3F);
    }
    if ((n == 3 && code < 0x800) || (n == 4 && (code < 0x10000 || code > 0x10FFFF)) ||
        (code >= 0xD800 && code <= 0xDFFF)) {
      return i;
    }
    i += n;
  }
  return std::string::npos;
}

// What one conversion may produce. YAML aliases share nodes, so a few hundred bytes can describe
// a cycle (`&a [*a]`) or an exponentially large tree ("billion laughs"); both stop here with a
// ConfigError instead of recursing without end or expanding without bound.
struct Budget {
  const std::string& source;
  size_t values = 0;
  size_t bytes = 0;  // of scalar text
};

Json NodeToJson(const YAML::Node& node, Budget& budget, int depth) {
  const std::string& source = budget.source;
  if (depth > kMaxYamlDepth) {
    throw ConfigError(internal::Concat("cannot parse YAML in ", source, ": nested deeper than ",
                                       kMaxYamlDepth,
                                       " levels (a cyclic alias such as '&a [*a]'?)"));
  }
  if (node.IsScalar()) budget.bytes += node.Scalar().size();
  if (++budget.values > kMaxYamlValues || budget.bytes > kMaxYamlBytes) {
    throw ConfigError(internal::Concat(
        "cannot parse YAML in ", source, ": it expands to more than ", kMaxYamlValues,
        " values or ", kMaxYamlBytes, " bytes of text (aliases repeated without bound?)"));
  }
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return Json(nullptr);
    case YAML::NodeType::Scalar:
      return ScalarToJson(node);
    case YAML::NodeType::Sequence: {
      Json out = Json::array();
      for (const auto& item : node) out.push_back(NodeToJson(item, budget, depth + 1));
      return out;
    }
    case YAML::NodeType::Map: {
      Json out = Json::object();
      for (const auto& kv : node) {
        if (!kv.first.IsScalar()) {
          throw ConfigError(
              "cannot parse YAML in " + source + " (line " +
              std::to_string(kv.first.Mark().line + 1) +
              "): a mapping key must be a plain scalar (not a list, mapping or null)");
        }
        const std::string& key = kv.first.Scalar();
        if (out.contains(key)) {
          throw ConfigError("duplicate key '" + key + "' in " + source + " (line " +
                            std::to_string(kv.first.Mark().line + 1) + ")");
        }
        out[key] = NodeToJson(kv.second, budget, depth + 1);
      }
      return out;
    }
  }
  return Json(nullptr);
}

void Emit(YAML::Emitter& out, const Json& j) {
  if (j.is_object()) {
    out << YAML::BeginMap;
    for (auto it = j.begin(); it != j.end(); ++it) {
      out << YAML::Key << it.key() << YAML::Value;
      Emit(out, it.value());
    }
    out << YAML::EndMap;
  } else if (j.is_array()) {
    const bool flat =
        std::all_of(j.begin(), j.end(), [](const Json& e) { return e.is_primitive(); });
    out << (flat ? YAML::Flow : YAML::Block) << YAML::BeginSeq;
    for (const auto& e : j) Emit(out, e);
    out << YAML::EndSeq;
  } else if (j.is_boolean()) {
    out << (j.get<bool>() ? "true" : "false");
  } else if (j.is_number_integer()) {
    out << j.get<long long>();
  } else if (j.is_number_unsigned()) {
    out << j.get<unsigned long long>();
  } else if (j.is_number_float()) {
    // Shortest round-trip form, always with a decimal point so it reads back as a number.
    std::string s = Json(j.get<double>()).dump();
    if (s.find_first_of(".eE") == std::string::npos && s.find("inf") == std::string::npos)
      s += ".0";
    out << s;
  } else if (j.is_string()) {
    out << YAML::DoubleQuoted << j.get<std::string>();
  } else {
    out << YAML::Null;
  }
}

}  // namespace

Json ParseYaml(const std::string& text, const std::string& source) {
  try {
    if (text.size() > kMaxYamlBytes) {
      throw ConfigError(internal::Concat("cannot parse YAML in ", source, ": ", text.size(),
                                         " bytes is more than the limit of ", kMaxYamlBytes));
    }
    if (const size_t bad = InvalidUtf8(text); bad != std::string::npos) {
      throw ConfigError(internal::Concat("cannot parse YAML in ", source,
                                         ": not valid UTF-8 (byte offset ", bad, ")"));
    }
    Budget budget{source};
    return NodeToJson(YAML::Load(text), budget, 0);
  } catch (const YAML::Exception& e) {
    throw ConfigError("cannot parse YAML in " + source + ": " + e.what());
  }
}

Json LoadYamlFile(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw ConfigError("config file '" + path + "' is a directory; expected a YAML file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("cannot read config file '" + path + "'");
  // Read at most one byte past the limit: /dev/zero or an endless pipe stops here.
  std::string text;
  char chunk[1 << 16];
  while (in && text.size() <= kMaxYamlBytes) {
    in.read(chunk, sizeof(chunk));
    text.append(chunk, static_cast<size_t>(in.gcount()));
  }
  if (text.size() > kMaxYamlBytes) {
    throw ConfigError(internal::Concat("config file '", path, "' is larger than the limit of ",
                                       kMaxYamlBytes, " bytes"));
  }
  if (in.bad()) throw ConfigError("cannot read config file '" + path + "'");
  return ParseYaml(text, "'" + path + "'");
}

std::string ToYaml(const Json& tree) {
  YAML::Emitter out;
  Emit(out, tree);
  return std::string(out.c_str()) + "\n";
}

void ApplyOverride(Json& tree, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set expects key.path=value, got '" + assignment + "'");
  }
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  Json value = text.empty() ? Json("") : ParseYaml(text, "--set " + key);
  internal::Assign(tree, internal::SplitPath(key), std::move(value));
}

void ApplyOverrides(Json& tree, const std::vector<std::string>& assignments) {
  for (const auto& a : assignments) ApplyOverride(tree, a);
}

void MergeInto(Json& base, const Json& overlay) {
  if (!overlay.is_object() || !base.is_object()) {
    base = overlay;
    return;
  }
  for (auto it = overlay.begin(); it != overlay.end(); ++it) {
    if (base.contains(it.key())) {
      MergeInto(base[it.key()], it.value());
    } else {
      base[it.key()] = it.value();
    }
  }
}

}  // namespace neuromod
