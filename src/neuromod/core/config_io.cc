#include "neuromod/core/config_io.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace neuromod {
namespace {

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

Json NodeToJson(const YAML::Node& node, const std::string& source) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return Json(nullptr);
    case YAML::NodeType::Scalar:
      return ScalarToJson(node);
    case YAML::NodeType::Sequence: {
      Json out = Json::array();
      for (const auto& item : node) out.push_back(NodeToJson(item, source));
      return out;
    }
    case YAML::NodeType::Map: {
      Json out = Json::object();
      for (const auto& kv : node) {
        const auto key = kv.first.as<std::string>();
        if (out.contains(key)) {
          throw ConfigError("duplicate key '" + key + "' in " + source + " (line " +
                            std::to_string(kv.first.Mark().line + 1) + ")");
        }
        out[key] = NodeToJson(kv.second, source);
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
    return NodeToJson(YAML::Load(text), source);
  } catch (const YAML::Exception& e) {
    throw ConfigError("cannot parse YAML in " + source + ": " + e.what());
  }
}

Json LoadYamlFile(const std::string& path) {
  if (std::filesystem::is_directory(path)) {
    throw ConfigError("config file '" + path + "' is a directory; expected a YAML file");
  }
  std::ifstream in(path);
  if (!in) throw ConfigError("cannot read config file '" + path + "'");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParseYaml(buffer.str(), "'" + path + "'");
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
