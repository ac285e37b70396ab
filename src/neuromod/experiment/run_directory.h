// Run directories (docs/cli.md: DIR/experiment.yaml, DIR/<method>/seed<k>/...) and the rules that
// keep their contents safe: an existing non-empty directory is refused unless the user asks to
// resume it or to replace it; a resumed run must have the configuration it was started with.
//
// neuromod never deletes what it did not write. A directory is a run directory if it holds the
// marker file `.neuromod-run` (written when neuromod creates or first uses the directory). A
// directory from before the marker existed is accepted if it looks exactly like a run: an
// experiment.yaml that is a mapping with `kind` and a `methods` list, at least one
// `<method>/seed<k>/` folder of a listed method, and nothing else at the top level but report.md
// and plots/ — a folder holding a user's own experiment.yaml beside other files is not one.
// --force (kReplace) then removes only what runs write at the top level (the marker,
// experiment.yaml, report.md, plots/, `<method>/` folders holding only `seed<k>/` folders) and
// refuses, listing them, if anything else is there.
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

// True if `dir` holds a neuromod run (the marker, or an unmarked run as described above).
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

// Deletes the temporaries (`<name>.neuromod-tmp.<pid>`, core/files.h) that a killed writer left
// under `dir`; any other file stays. Returns how many it removed.
int RemoveStaleTemporaries(const std::string& dir);

}  // namespace neuromod::experiment

#endif  // NEUROMOD_EXPERIMENT_RUN_DIRECTORY_H_
