#include "neuromod/experiment/run_directory.h"

#include <algorithm>
#include <filesystem>
#include <regex>

#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/files.h"

namespace neuromod::experiment {
namespace fs = std::filesystem;

namespace {

bool IsPlainDirectory(const fs::path& p) {
  std::error_code error;
  return fs::symlink_status(p, error).type() == fs::file_type::directory;
}

// A `<method>/` folder as runs leave it: only `seed<k>/` folders inside, at least one.
bool IsMethodFolder(const fs::path& p) {
  static const std::regex kSeed(R"(seed[0-9]+)");
  if (!IsPlainDirectory(p)) return false;
  int seeds = 0;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(p, error)) {
    if (!IsPlainDirectory(entry.path()) ||
        !std::regex_match(entry.path().filename().string(), kSeed)) {
      return false;
    }
    ++seeds;
  }
  return !error && seeds > 0;
}

// Top-level entries of `dir` that a neuromod run does not write (see the header).
std::vector<std::string> ForeignEntries(const std::string& dir) {
  std::vector<std::string> foreign;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    std::error_code error;
    const bool regular = fs::symlink_status(entry.path(), error).type() == fs::file_type::regular;
    if ((regular && (name == kRunMarker || name == "experiment.yaml" || name == "report.md")) ||
        (name == "plots" && IsPlainDirectory(entry.path())) || IsMethodFolder(entry.path())) {
      continue;
    }
    foreign.push_back(name);
  }
  std::sort(foreign.begin(), foreign.end());
  return foreign;
}

// A run directory written before the marker existed: experiment.yaml as neuromod writes it (a
// mapping with `kind` and a `methods` list) and nothing but run output beside it, with at least
// one `<method>/seed<k>/` folder of a listed method.
bool IsUnmarkedRunDirectory(const std::string& dir) {
  const fs::path yaml = fs::path(dir) / "experiment.yaml";
  std::error_code error;
  if (fs::symlink_status(yaml, error).type() != fs::file_type::regular) return false;
  Json stored;
  try {
    stored = LoadYamlFile(yaml.string());
  } catch (const ConfigError&) {
    return false;
  }
  if (!stored.is_object() || !stored.contains("kind") || !stored["kind"].is_string() ||
      !stored.contains("methods") || !stored["methods"].is_array()) {
    return false;
  }
  if (!ForeignEntries(dir).empty()) return false;
  for (const auto& m : stored["methods"]) {
    if (m.is_string() && !m.get<std::string>().empty() &&
        IsMethodFolder(fs::path(dir) / m.get<std::string>())) {
      return true;
    }
  }
  return false;
}

std::string Listed(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < 5; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > 5) out += ", ... (" + std::to_string(names.size()) + " entries)";
  return out;
}

}  // namespace

bool IsRunDirectory(const std::string& dir) {
  std::error_code error;
  if (fs::symlink_status(fs::path(dir) / kRunMarker, error).type() == fs::file_type::regular) {
    return true;
  }
  return IsUnmarkedRunDirectory(dir);
}

void PrepareRunDirectory(const std::string& dir, ExistingDirectory mode) {
  try {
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
        throw UsageError("--out '" + dir + "' is not empty and holds no neuromod run (no " +
                         kRunMarker + " marker); refusing to " +
                         (mode == ExistingDirectory::kReplace ? "delete" : "resume in") +
                         " it — choose another --out");
      }
      if (mode == ExistingDirectory::kReplace) {
        const auto foreign = ForeignEntries(dir);
        if (!foreign.empty()) {
          throw UsageError("--force: '" + dir + "' holds entries a neuromod run does not write (" +
                           Listed(foreign) +
                           "); refusing to delete anything — move them or choose another --out");
        }
        for (const auto& entry : fs::directory_iterator(dir)) fs::remove_all(entry.path());
      }
    }
    fs::create_directories(dir);
  } catch (const fs::filesystem_error& e) {
    throw RuntimeFailure("cannot prepare run directory '" + dir + "': " + e.code().message());
  }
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
  // Only WriteFileAtomic's own temporaries (kTemporaryInfix, core/files.h); a user's
  // `notes.tmp.1` — or an older version's `eval.csv.tmp.<pid>` — stays.
  static const std::regex kTemporary(R"(.+\.neuromod-tmp\.[0-9]+)");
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
