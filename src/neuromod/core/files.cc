#include "neuromod/core/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "neuromod/core/error.h"

namespace neuromod {
namespace fs = std::filesystem;
namespace {
// WriteFileAtomic's temporaries are `<path>.neuromod-tmp.<pid>`: the infix is neuromod's own, so
// a resumed run deletes only temporaries it wrote (experiment/run_directory.h RemoveStale-
// Temporaries), never a user's `notes.tmp.1`.
constexpr const char* kTemporaryInfix = ".neuromod-tmp.";
// ReadFile stops here: a device such as /dev/zero or an endless pipe is refused, not read on.
constexpr size_t kMaxReadBytes = size_t{256} << 20;  // no run file is near this
}  // namespace

void WriteFileAtomic(const std::string& path, std::string_view content) {
  const fs::path target(path);
  if (target.has_parent_path()) {
    std::error_code error;
    fs::create_directories(target.parent_path(), error);
    if (error) {
      throw RuntimeFailure("cannot create directory '" + target.parent_path().string() +
                           "': " + error.message());
    }
  }
  const std::string tmp = path + kTemporaryInfix + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw RuntimeFailure("cannot write '" + tmp + "': " + std::strerror(errno));
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw RuntimeFailure("cannot write '" + tmp + "': " + std::strerror(errno));
    }
    written += static_cast<size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    throw RuntimeFailure("cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(errno));
  }
}

std::string ReadFile(const std::string& path) {
  const size_t max_bytes = kMaxReadBytes;
  std::error_code error;
  if (fs::is_directory(path, error)) throw RuntimeFailure("'" + path + "' is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RuntimeFailure("cannot read '" + path + "'");
  std::string text;
  std::vector<char> chunk(size_t{1} << 16);
  while (in && text.size() <= max_bytes) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    text.append(chunk.data(), static_cast<size_t>(in.gcount()));
  }
  if (text.size() > max_bytes) {
    throw RuntimeFailure("'" + path + "' is larger than the limit of " + std::to_string(max_bytes) +
                         " bytes");
  }
  if (in.bad()) throw RuntimeFailure("cannot read '" + path + "'");
  return text;
}

bool FileExists(const std::string& path) { return fs::exists(path); }

}  // namespace neuromod
