#include "neuromod/core/checksum.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "neuromod/core/error.h"
#include "neuromod/core/files.h"

namespace neuromod {
namespace {
namespace checksum_test {

TEST(Checksum, KnownSha256Vectors) {
  // FIPS 180-2 test vectors.
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Checksum, FileDigestEqualsBytesDigestAndMissingFilesAreNamed) {
  const auto path =
      (std::filesystem::temp_directory_path() / "neuromod_checksum_test.bin").string();
  std::string bytes(200000, 'x');
  bytes[12345] = 'y';
  WriteFileAtomic(path, bytes);
  EXPECT_EQ(Sha256OfFile(path), Sha256Hex(bytes));
  std::filesystem::remove(path);
  try {
    Sha256OfFile(path);
    FAIL();
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}

}  // namespace checksum_test
}  // namespace
}  // namespace neuromod
