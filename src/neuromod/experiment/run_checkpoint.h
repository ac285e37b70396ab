// A run's checkpoint, shared by every experiment kind (curriculum iterations and task boundaries,
// meta-RL iterations, GA generations).
//
// DIR/checkpoint/ holds state.json (the protocol's bookkeeping), the payload files the run
// writes (e.g. agent/agent.pt, population.bin) and MANIFEST.json (every file's size and SHA-256).
// Save writes DIR/checkpoint.new and swaps it in: checkpoint → checkpoint.old, checkpoint.new →
// checkpoint, then checkpoint.old is removed, so a crash at any moment leaves one complete
// checkpoint (`checkpoint`, or `checkpoint.old` between the two renames), which Load finds.
// Load verifies the manifest first: a missing, truncated or altered file is a RuntimeFailure
// naming it — never a crash or a silently different result. StateReader then reads state.json's
// fields with their types and ranges checked, naming the file and key on failure.
#ifndef NEUROMOD_EXPERIMENT_RUN_CHECKPOINT_H_
#define NEUROMOD_EXPERIMENT_RUN_CHECKPOINT_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "neuromod/core/config.h"

namespace neuromod::experiment {

class RunCheckpoint {
 public:
  // `run_dir` is DIR/<method>/seed<k>.
  explicit RunCheckpoint(std::string run_dir);

  // Writes payload files into the staging directory it is given.
  using PayloadWriter = std::function<void(const std::string& staging_dir)>;
  void Save(const Json& state, const PayloadWriter& write_payload = {});

  struct Snapshot {
    std::string dir;  // the verified checkpoint directory (payload files are read from here)
    Json state;       // state.json
  };
  // The complete checkpoint on disk, verified; nullopt if there is none.
  std::optional<Snapshot> Load() const;
  // Whether a complete checkpoint exists (without verifying it).
  bool Exists() const;

  const std::string& run_dir() const { return run_dir_; }
  std::string path() const { return run_dir_ + "/checkpoint"; }

 private:
  std::string Complete() const;  // checkpoint or checkpoint.old with a state.json; "" if none
  std::string run_dir_;
};

// Typed, range-checked access to a checkpoint's state.json.
class StateReader {
 public:
  StateReader(const Json& state, std::string file);

  const Json& At(const std::string& key) const;  // present
  int64_t Int(const std::string& key, int64_t lo, int64_t hi) const;
  double Number(const std::string& key, double lo, double hi) const;  // finite, in [lo, hi]
  bool Bool(const std::string& key) const;
  std::vector<double> Numbers(const std::string& key, size_t size) const;  // exactly `size`
  std::vector<std::string> Strings(const std::string& key) const;
  const Json& Array(const std::string& key) const;
  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const;
  const std::string& file() const { return file_; }

 private:
  const Json& state_;
  std::string file_;
};

}  // namespace neuromod::experiment

#endif  // NEUROMOD_EXPERIMENT_RUN_CHECKPOINT_H_
