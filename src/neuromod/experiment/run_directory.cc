#include "neuromod/experiment/run_directory.h"

#include <algorithm>
#include <filesystem>
#include <regex>

#include "neuromod/core/error.h"
#include "neuromod/core/files.h"

namespace neuromod::experiment {
namespace fs = std::filesystem;

bool IsRunDirectory(const std::string& dir) {
  return fs::exists(fs::path(dir) / kRunMarker) || fs::exists(fs::path(dir) / "experiment.yaml");
}

void PrepareRunDirectory(const std::string& dir, ExistingDirectory mode) {
  if (fs::exists(dir) && !fs::is_directory(dir)) {
    throw UsageError("--out '" + dir + "' exists and is not a directory");
  }
  if (fs::exists(dir) && !fs::is_empty(dir)) {
    if (mode == ExistingDirectory::kRefuse) {
      throw UsageError("--out '" + dir +
                       "' exists and is not empty; pass --resume to continue it from its "
                       "checkpoints or --force to replace it");
    }
    if (!IsRunDirectory(dir)) {
      throw UsageError("--out '" + dir +
                       "' is not empty and holds no neuromod run (no experiment.yaml or " +
                       kRunMarker + "); refusing to " +
                       (mode == ExistingDirectory::kReplace ? "delete" : "resume in") +
                       " it — choose another --out");
    }
    if (mode == ExistingDirectory::kReplace) {
      for (const auto& entry : fs::directory_iterator(dir)) fs::remove_all(entry.path());
    }
  }
  fs::create_directories(dir);
  const std::string marker = (fs::path(dir) / kRunMarker).string();
  if (!fs::exists(marker)) WriteFileAtomic(marker, "neuromod run directory\n");
}

namespace {
void Diff(const Json& a, const Json& b, const std::string& prefix, std::vector<std::string>& out) {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
      if (!b.contains(it.key())) {
        out.push_back(key);
      } else {
        Diff(it.value(), b[it.key()], key, out);
      }
    }
    for (auto it = b.begin(); it != b.end(); ++it) {
      if (!a.contains(it.key())) out.push_back(prefix.empty() ? it.key() : prefix + "." + it.key());
    }
    return;
  }
  // Numbers compare by value (1 and 1.0 are the same setting).
  if (a.is_number() && b.is_number()) {
    if (a.get<double>() != b.get<double>()) out.push_back(prefix);
    return;
  }
  if (a != b) out.push_back(prefix.empty() ? "<root>" : prefix);
}
}  // namespace

std::vector<std::string> ConfigDifferences(const Json& a, const Json& b,
                                           const std::vector<std::string>& ignore) {
  Json x = a, y = b;
  for (const auto& k : ignore) {
    if (x.is_object()) x.erase(k);
    if (y.is_object()) y.erase(k);
  }
  std::vector<std::string> out;
  Diff(x, y, "", out);
  std::sort(out.begin(), out.end());
  return out;
}

int RemoveStaleTemporaries(const std::string& dir) {
  if (!fs::is_directory(dir)) return 0;
  static const std::regex kTemporary(R"(.*\.tmp\.[0-9]+)");
  std::vector<fs::path> stale;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file() && std::regex_match(entry.path().filename().string(), kTemporary)) {
      stale.push_back(entry.path());
    }
  }
  for (const auto& p : stale) fs::remove(p);
  return static_cast<int>(stale.size());
}

}  // namespace neuromod::experiment
