// File-system helpers with the project's safety rules: files are written atomically (write a
// temporary beside the target, fsync, rename), and run directories are never silently replaced.
#ifndef NEUROMOD_CORE_FILES_H_
#define NEUROMOD_CORE_FILES_H_

#include <string>
#include <string_view>

namespace neuromod {

// Writes `content` to `path` atomically; creates parent directories. Throws RuntimeFailure.
void WriteFileAtomic(const std::string& path, std::string_view content);
// Reads a whole file. Throws RuntimeFailure if it cannot be read.
std::string ReadFile(const std::string& path);
bool FileExists(const std::string& path);

// How `PrepareRunDirectory` treats an existing non-empty directory.
enum class ExistingDirectory { kRefuse, kResume, kReplace };

// Ensures `dir` exists. If it exists and is not empty: kRefuse throws UsageError (naming --resume
// and --force), kResume keeps it, kReplace deletes its contents.
void PrepareRunDirectory(const std::string& dir, ExistingDirectory mode);

}  // namespace neuromod

#endif  // NEUROMOD_CORE_FILES_H_
