#include "neuromod/core/checksum.h"

#include <openssl/evp.h>

#include <array>
#include <fstream>
#include <memory>

#include "neuromod/core/error.h"

namespace neuromod {
namespace {

struct DigestContext {
  DigestContext() : ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
    NEUROMOD_CHECK(ctx && EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) == 1,
                   "cannot initialise SHA-256");
  }
  void Update(const void* data, size_t size) {
    NEUROMOD_CHECK(EVP_DigestUpdate(ctx.get(), data, size) == 1, "SHA-256 update failed");
  }
  std::string HexDigest() {
    std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
    unsigned int length = 0;
    NEUROMOD_CHECK(EVP_DigestFinal_ex(ctx.get(), digest.data(), &length) == 1,
                   "SHA-256 final failed");
    static const char* kHex = "0123456789abcdef";
    std::string out;
    for (unsigned int i = 0; i < length; ++i) {
      out += kHex[digest[i] >> 4];
      out += kHex[digest[i] & 15];
    }
    return out;
  }
  std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> ctx;
};

}  // namespace

std::string Sha256Hex(std::string_view bytes) {
  DigestContext d;
  d.Update(bytes.data(), bytes.size());
  return d.HexDigest();
}

std::string Sha256OfFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RuntimeFailure("cannot read '" + path + "'");
  DigestContext d;
  std::array<char, 1 << 16> buffer{};
  while (in) {
    in.read(buffer.data(), buffer.size());
    if (in.gcount() > 0) d.Update(buffer.data(), static_cast<size_t>(in.gcount()));
  }
  if (in.bad()) throw RuntimeFailure("cannot read '" + path + "'");
  return d.HexDigest();
}

}  // namespace neuromod
