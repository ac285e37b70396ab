// File-system helpers with the project's safety rules: files are written atomically (write a
// temporary beside the target, fsync, rename). Run directories: experiment/run_directory.h.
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

}  // namespace neuromod

#endif  // NEUROMOD_CORE_FILES_H_
