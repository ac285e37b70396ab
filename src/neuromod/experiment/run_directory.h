// Run directories (CONTRACT.md: DIR/experiment.yaml, DIR/<method>/seed<k>/...) and the rules that
// keep their contents safe: an existing non-empty directory is refused unless the user asks to
// resume it or to replace it; only a directory that holds a neuromod run (its marker file or
// experiment.yaml) is ever deleted; a resumed run must have the configuration it was started with.
#ifndef NEUROMOD_EXPERIMENT_RUN_DIRECTORY_H_
#define NEUROMOD_EXPERIMENT_RUN_DIRECTORY_H_

#include <string>
#include <vector>

#include "neuromod/core/config.h"

namespace neuromod::experiment {

// The file that marks a directory as a neuromod run directory (written when it is created).
inline constexpr const char* kRunMarker = ".neuromod-run";

// How `PrepareRunDirectory` treats an existing non-empty directory.
enum class ExistingDirectory { kRefuse, kResume, kReplace };

// True if `dir` holds a neuromod run (the marker or an experiment.yaml).
bool IsRunDirectory(const std::string& dir);

// Ensures `dir` exists and carries the run marker. If it exists and is not empty: kRefuse throws
// UsageError (naming --resume and --force); kResume keeps it (UsageError if it is not a run
// directory); kReplace deletes its contents, but only if it is a run directory (else
// UsageError: neuromod never empties a folder it did not create).
void PrepareRunDirectory(const std::string& dir, ExistingDirectory mode);

// Key paths (a.b.c) whose values differ between two resolved configs, keys present in only one
// included, sorted. Keys in `ignore` (top-level names) are skipped.
std::vector<std::string> ConfigDifferences(const Json& a, const Json& b,
                                           const std::vector<std::string>& ignore = {});

// Deletes temporary files (`<name>.tmp.<pid>`) that a killed writer left under `dir`; returns
// how many it removed.
int RemoveStaleTemporaries(const std::string& dir);

}  // namespace neuromod::experiment

#endif  // NEUROMOD_EXPERIMENT_RUN_DIRECTORY_H_
