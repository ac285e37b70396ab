#include "neuromod/evolution/genome_io.h"

#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>

#include "neuromod/core/error.h"

namespace neuromod::evolution {
namespace {

constexpr char kMagic[8] = {'N', 'M', 'G', 'E', 'N', 'O', 'M', 'E'};
constexpr uint32_t kVersion = 1;
constexpr int kMaxRows = 1 << 16;
const char* const kRuleNames[kRuleGenes] = {"A", "B", "C", "D", "eta"};

template <class T>
void Put(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <class T>
T Get(std::istream& in, const std::string& file) {
  T value{};
  if (!in.read(reinterpret_cast<char*>(&value), sizeof(T))) {
    throw RuntimeFailure("genome file " + file + " is truncated");
  }
  return value;
}

void CheckShape(int num_inputs, int num_outputs, int rows, const std::string& file) {
  if (num_inputs < 0 || num_outputs < 1 || rows < num_inputs + 1 + num_outputs || rows > kMaxRows) {
    throw RuntimeFailure(internal::Concat("genome file ", file, ": impossible shape (", num_inputs,
                                          " inputs, ", num_outputs, " outputs, ", rows, " rows)"));
  }
}

}  // namespace

void WriteGenomes(std::ostream& out, const std::vector<Genome>& genomes) {
  out.write(kMagic, sizeof(kMagic));
  Put(out, kVersion);
  Put(out, static_cast<uint64_t>(genomes.size()));
  for (const Genome& g : genomes) {
    Put(out, static_cast<int32_t>(g.num_inputs));
    Put(out, static_cast<int32_t>(g.num_outputs));
    Put(out, static_cast<int32_t>(g.rows()));
    out.write(reinterpret_cast<const char*>(g.types.data()),
              static_cast<std::streamsize>(g.rows()));
    out.write(reinterpret_cast<const char*>(g.weights.data()),
              static_cast<std::streamsize>(g.weights.size() * sizeof(double)));
    out.write(reinterpret_cast<const char*>(g.rule.data()),
              static_cast<std::streamsize>(g.rule.size() * sizeof(double)));
  }
}

std::vector<Genome> ReadGenomes(std::istream& in, const std::string& file) {
  char magic[sizeof(kMagic)];
  if (!in.read(magic, sizeof(magic)) || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) {
    throw RuntimeFailure("genome file " + file + " is not a neuromod genome file");
  }
  if (const auto version = Get<uint32_t>(in, file); version != kVersion) {
    throw RuntimeFailure(internal::Concat("genome file ", file, " has version ", version,
                                          "; this build reads version ", kVersion));
  }
  const auto count = Get<uint64_t>(in, file);
  if (count > (uint64_t{1} << 24)) {
    throw RuntimeFailure(internal::Concat("genome file ", file, ": impossible count ", count));
  }
  std::vector<Genome> genomes(static_cast<size_t>(count));
  for (Genome& g : genomes) {
    g.num_inputs = Get<int32_t>(in, file);
    g.num_outputs = Get<int32_t>(in, file);
    const int rows = Get<int32_t>(in, file);
    CheckShape(g.num_inputs, g.num_outputs, rows, file);
    g.types.resize(static_cast<size_t>(rows));
    g.weights.resize(static_cast<size_t>(rows) * static_cast<size_t>(rows - g.num_inputs - 1));
    if (!in.read(reinterpret_cast<char*>(g.types.data()), rows) ||
        !in.read(reinterpret_cast<char*>(g.weights.data()),
                 static_cast<std::streamsize>(g.weights.size() * sizeof(double))) ||
        !in.read(reinterpret_cast<char*>(g.rule.data()),
                 static_cast<std::streamsize>(g.rule.size() * sizeof(double)))) {
      throw RuntimeFailure("genome file " + file + " is truncated");
    }
    for (NeuronType t : g.types) {
      if (t != NeuronType::kStandard && t != NeuronType::kModulatory) {
        throw RuntimeFailure("genome file " + file + ": unknown neuron type");
      }
    }
    for (double w : g.weights) {
      if (!std::isfinite(w)) throw RuntimeFailure("genome file " + file + ": non-finite gene");
    }
  }
  return genomes;
}

Json GenomeToJson(const Genome& g) {
  Json types = Json::array();
  for (NeuronType t : g.types)
    types.push_back(t == NeuronType::kModulatory ? "modulatory" : "standard");
  Json weights = Json::array();
  const int targets = g.targets();
  for (int r = 0; r < g.rows(); ++r) {
    Json row = Json::array();
    for (int c = 0; c < targets; ++c) {
      row.push_back(g.weights[static_cast<size_t>(r * targets + c)]);
    }
    weights.push_back(row);
  }
  Json rule = Json::object();
  for (int k = 0; k < kRuleGenes; ++k) rule[kRuleNames[k]] = g.rule[static_cast<size_t>(k)];
  return {{"num_inputs", g.num_inputs},
          {"num_outputs", g.num_outputs},
          {"types", types},
          {"weights", weights},
          {"rule", rule}};
}

Genome GenomeFromJson(const Json& json, const std::string& file) {
  auto fail = [&](const std::string& key) -> void {
    throw RuntimeFailure("genome file " + file + ": key '" + key + "' is missing or malformed");
  };
  Genome g;
  try {
    g.num_inputs = json.at("num_inputs").get<int>();
    g.num_outputs = json.at("num_outputs").get<int>();
    const Json& types = json.at("types");
    const Json& weights = json.at("weights");
    if (!types.is_array()) fail("types");
    const int rows = static_cast<int>(types.size());
    CheckShape(g.num_inputs, g.num_outputs, rows, file);
    for (const Json& t : types) {
      const std::string name = t.get<std::string>();
      if (name != "standard" && name != "modulatory") fail("types");
      g.types.push_back(name == "modulatory" ? NeuronType::kModulatory : NeuronType::kStandard);
    }
    const int targets = rows - g.num_inputs - 1;
    if (!weights.is_array() || static_cast<int>(weights.size()) != rows) fail("weights");
    for (const Json& row : weights) {
      if (!row.is_array() || static_cast<int>(row.size()) != targets) fail("weights");
      for (const Json& w : row) {
        const double v = w.get<double>();
        if (!std::isfinite(v)) fail("weights");
        g.weights.push_back(v);
      }
    }
    for (int k = 0; k < kRuleGenes; ++k) {
      g.rule[static_cast<size_t>(k)] = json.at("rule").at(kRuleNames[k]).get<double>();
    }
  } catch (const Json::exception& e) {
    throw RuntimeFailure("genome file " + file + ": " + e.what());
  }
  return g;
}

}  // namespace neuromod::evolution
