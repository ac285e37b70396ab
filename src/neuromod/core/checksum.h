// SHA-256 digests (OpenSSL's libcrypto) of byte strings and files, as lowercase hex: what run
// checkpoints record per file and verify on load, so a truncated or corrupted file is named
// instead of silently giving wrong results.
#ifndef NEUROMOD_CORE_CHECKSUM_H_
#define NEUROMOD_CORE_CHECKSUM_H_

#include <string>
#include <string_view>

namespace neuromod {

std::string Sha256Hex(std::string_view bytes);
// Throws RuntimeFailure naming the file if it cannot be read.
std::string Sha256OfFile(const std::string& path);

}  // namespace neuromod

#endif  // NEUROMOD_CORE_CHECKSUM_H_
