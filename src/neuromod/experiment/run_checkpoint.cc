#include "neuromod/experiment/run_checkpoint.h"

#include <cmath>
#include <filesystem>

#include "neuromod/core/checksum.h"
#include "neuromod/core/error.h"
#include "neuromod/core/files.h"
#include "neuromod/core/json_file.h"

namespace neuromod::experiment {
namespace fs = std::filesystem;
namespace {

constexpr const char* kManifest = "MANIFEST.json";

// {relative path: {size, sha256}} of every regular file under `dir` except the manifest.
Json Manifest(const std::string& dir) {
  Json files = Json::object();
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string rel = fs::relative(entry.path(), dir).generic_string();
    if (rel == kManifest) continue;
    files[rel] = {{"size", entry.file_size()}, {"sha256", Sha256OfFile(entry.path().string())}};
  }
  return files;
}

// A manifest entry names a file inside the checkpoint: relative, without "..".
bool InsideCheckpoint(const std::string& rel) {
  const fs::path p(rel);
  if (rel.empty() || p.is_absolute()) return false;
  for (const auto& part : p) {
    if (part == "..") return false;
  }
  return true;
}

void Verify(const std::string& dir) {
  const std::string manifest_path = dir + "/" + kManifest;
  if (!fs::exists(manifest_path)) {
    throw RuntimeFailure("checkpoint " + dir + " has no " + kManifest +
                         " (written by an older version or damaged); it cannot be verified");
  }
  Json manifest;
  try {
    manifest = ReadJsonFile(manifest_path);
  } catch (const RuntimeFailure& e) {
    throw RuntimeFailure(std::string("checkpoint manifest: ") + e.what());
  }
  if (!manifest.is_object() || !manifest.contains("files") || !manifest["files"].is_object()) {
    throw RuntimeFailure("checkpoint manifest " + manifest_path + " is malformed");
  }
  for (const auto& [rel, info] : manifest["files"].items()) {
    if (!InsideCheckpoint(rel) || !info.is_object() || !info.contains("size") ||
        !info["size"].is_number_unsigned() || !info.contains("sha256") ||
        !info["sha256"].is_string()) {
      throw RuntimeFailure("checkpoint manifest " + manifest_path + " is malformed at '" + rel +
                           "'");
    }
    const std::string file = dir + "/" + rel;
    std::error_code error;
    if (!fs::exists(file, error)) throw RuntimeFailure("checkpoint file " + file + " is missing");
    // A device or pipe in place of a payload file would be hashed forever.
    if (!fs::is_regular_file(file, error)) {
      throw RuntimeFailure("checkpoint file " + file + " is not a regular file");
    }
    if (fs::file_size(file, error) != info["size"].get<uint64_t>() || error ||
        Sha256OfFile(file) != info["sha256"].get<std::string>()) {
      throw RuntimeFailure("checkpoint file " + file +
                           " does not match its checksum (corrupted or edited); delete the run's "
                           "checkpoint to restart it");
    }
  }
}

}  // namespace

RunCheckpoint::RunCheckpoint(std::string run_dir) : run_dir_(std::move(run_dir)) {}

void RunCheckpoint::Save(const Json& state, const PayloadWriter& write_payload) {
  const std::string dir = path();
  const std::string fresh = dir + ".new";
  const std::string old = dir + ".old";
  fs::remove_all(fresh);
  fs::create_directories(fresh);
  if (write_payload) write_payload(fresh);
  WriteFileAtomic(fresh + "/state.json", state.dump());
  WriteFileAtomic(fresh + "/" + kManifest, Json({{"files", Manifest(fresh)}}).dump(1) + "\n");
  // Swap in the new checkpoint; a crash at any point leaves a complete one on disk.
  if (fs::exists(dir)) {
    fs::remove_all(old);
    fs::rename(dir, old);
  }
  fs::rename(fresh, dir);
  fs::remove_all(old);
}

std::string RunCheckpoint::Complete() const {
  for (const std::string& d : {path(), path() + ".old"}) {
    if (fs::exists(d + "/state.json") && fs::exists(d + "/" + kManifest)) return d;
  }
  for (const std::string& d : {path(), path() + ".old"}) {
    if (fs::exists(d + "/state.json")) return d;  // unverifiable: Load names it
  }
  return "";
}

bool RunCheckpoint::Exists() const { return !Complete().empty(); }

std::optional<RunCheckpoint::Snapshot> RunCheckpoint::Load() const {
  const std::string dir = Complete();
  if (dir.empty()) return std::nullopt;
  Verify(dir);
  const std::string file = dir + "/state.json";
  Snapshot s;
  s.dir = dir;
  try {
    s.state = ReadJsonFile(file);
  } catch (const RuntimeFailure& e) {
    throw RuntimeFailure(std::string("checkpoint state: ") + e.what());
  }
  if (!s.state.is_object()) throw RuntimeFailure("checkpoint state " + file + " is not an object");
  return s;
}

StateReader::StateReader(const Json& state, std::string file)
    : state_(state), file_(std::move(file)) {}

void StateReader::Fail(const std::string& key, const std::string& problem) const {
  throw RuntimeFailure("checkpoint " + file_ + ": key '" + key + "' " + problem);
}

const Json& StateReader::At(const std::string& key) const {
  if (!state_.is_object() || !state_.contains(key)) Fail(key, "is missing");
  return state_[key];
}

int64_t StateReader::Int(const std::string& key, int64_t lo, int64_t hi) const {
  const Json& v = At(key);
  if (!v.is_number_integer() && !v.is_number_unsigned()) Fail(key, "is not an integer");
  if (v.is_number_unsigned() && v.get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)) {
    Fail(key, "is out of range");
  }
  const auto x = v.get<int64_t>();
  if (x < lo || x > hi) {
    Fail(key, internal::Concat("= ", x, " is outside the allowed range [", lo, ", ", hi, "]"));
  }
  return x;
}

double StateReader::Number(const std::string& key, double lo, double hi) const {
  const Json& v = At(key);
  if (!v.is_number()) Fail(key, "is not a number");
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi) {
    Fail(key, internal::Concat("= ", x, " is outside the allowed range [", lo, ", ", hi, "]"));
  }
  return x;
}

bool StateReader::Bool(const std::string& key) const {
  const Json& v = At(key);
  if (!v.is_boolean()) Fail(key, "is not a boolean");
  return v.get<bool>();
}

const Json& StateReader::Array(const std::string& key) const {
  const Json& v = At(key);
  if (!v.is_array()) Fail(key, "is not a list");
  return v;
}

std::vector<double> StateReader::Numbers(const std::string& key, size_t size) const {
  const Json& v = Array(key);
  if (v.size() != size) Fail(key, internal::Concat("has ", v.size(), " entries; expected ", size));
  std::vector<double> out;
  for (const auto& x : v) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) Fail(key, "holds a non-number");
    out.push_back(x.get<double>());
  }
  return out;
}

std::vector<std::string> StateReader::Strings(const std::string& key) const {
  std::vector<std::string> out;
  for (const auto& x : Array(key)) {
    if (!x.is_string()) Fail(key, "holds a non-string");
    out.push_back(x.get<std::string>());
  }
  return out;
}

}  // namespace neuromod::experiment
