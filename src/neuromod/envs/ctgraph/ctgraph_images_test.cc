// Tests of the CT-graph image datasets against values generated with numpy 1.24 and
// scikit-image 0.19 (`CTgraph_images.compute_random_set`, `skimage.transform.rotate`).
#include "neuromod/envs/ctgraph/ctgraph_images.h"

#include <gtest/gtest.h>
#include <openssl/evp.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace neuromod::envs::ctgraph {
namespace {
namespace ctgraph_images_test {

std::string Sha256Hex(std::span<const uint8_t> data) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EXPECT_EQ(EVP_Digest(data.data(), data.size(), digest, &length, EVP_sha256(), nullptr), 1);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 15];
  }
  return hex;
}

std::vector<uint8_t> Image(const std::vector<uint8_t>& dataset, int index) {
  const auto begin = dataset.begin() + index * kImagePixels;
  return {begin, begin + kImagePixels};
}

constexpr uint8_t kSeed7Image2[kImagePixels] = {
    0,   0,   60,  127, 127, 76,  0,   0,   1,   0,   0,   0,   0,   0,   0,   28,  89,  15,
    0,   0,   64,  110, 48,  0,   0,   0,   0,   0,   0,   0,   0,   14,  125, 127, 127, 158,
    118, 125, 2,   0,   0,   0,   0,   31,  114, 127, 155, 254, 244, 254, 224, 42,  0,   0,
    0,   0,   3,   64,  216, 254, 254, 254, 204, 0,   0,   0,   0,   0,   0,   40,  142, 203,
    100, 223, 80,  0,   0,   0,   0,   0,   0,   102, 127, 127, 0,   1,   0,   0,   0,   0,
    0,   0,   52,  127, 127, 122, 0,   0,   0,   0,   21,  0,   0,   3,   114, 127, 127, 60,
    0,   0,   0,   1,   112, 102, 40,  64,  127, 127, 110, 0,   0,   0,   0,   62,  127, 127,
    142, 216, 155, 127, 48,  0,   0,   0,   0,   59,  122, 127, 203, 254, 254, 158, 0,   0,
};
constexpr uint8_t kSeed2Image3[kImagePixels] = {
    0,   0,   41,  223, 201, 127, 127, 127, 102, 14,  0,   0,   0,   34,  217, 254, 254, 204,
    127, 127, 127, 105, 28,  0,   28,  211, 254, 254, 254, 254, 207, 127, 127, 201, 217, 41,
    204, 254, 254, 254, 254, 254, 254, 210, 198, 254, 254, 223, 254, 254, 254, 254, 254, 254,
    254, 117, 80,  254, 254, 148, 254, 254, 254, 254, 254, 254, 123, 0,   0,   73,  152, 0,
    254, 254, 254, 254, 254, 130, 0,   0,   0,   0,   0,   0,   254, 254, 254, 254, 136, 0,
    0,   0,   0,   0,   0,   0,   223, 254, 254, 142, 0,   0,   0,   0,   0,   0,   0,   0,
    41,  217, 148, 0,   0,   0,   0,   0,   0,   0,   0,   0,   0,   21,  0,   0,   0,   67,
    97,  0,   0,   0,   0,   0,   0,   0,   0,   0,   61,  244, 254, 105, 0,   0,   0,   0,
};
constexpr uint8_t kNoise4Image3[kImagePixels] = {
    0,   0,   179, 250, 250, 250, 250, 229, 102, 1,   0,   0,   0,   0,   0,   93,  212, 250,
    250, 250, 164, 112, 55,  0,   0,   0,   0,   0,   143, 250, 250, 219, 125, 125, 125, 20,
    0,   0,   0,   34,  250, 250, 250, 162, 125, 125, 78,  0,   0,   0,   0,   103, 250, 250,
    216, 125, 125, 125, 33,  0,   0,   0,   0,   0,   66,  179, 160, 125, 125, 125, 125, 69,
    55,  0,   0,   0,   0,   70,  214, 158, 125, 125, 125, 125, 125, 91,  0,   0,   0,   183,
    250, 250, 141, 94,  125, 114, 125, 46,  0,   0,   44,  250, 250, 250, 34,  0,   39,  44,
    89,  0,   0,   0,   0,   38,  152, 143, 0,   0,   0,   0,   0,   0,   0,   0,   0,   0,
    0,   96,  46,  0,   0,   0,   0,   0,   0,   0,   0,   0,   55,  125, 125, 89,  0,   0,
};
constexpr uint8_t kNoisyRotated37[kImagePixels] = {
    0,   0,   0,   142, 162, 127, 112, 126, 27,  1,   0,   0,   0,   49,  200, 249, 251, 160,
    126, 110, 49,  3,   8,   0,   99,  252, 248, 251, 240, 183, 127, 127, 83,  87,  74,  0,
    192, 165, 200, 252, 252, 191, 130, 126, 127, 127, 125, 70,  5,   32,  104, 238, 249, 218,
    138, 129, 125, 116, 126, 73,  1,   4,   38,  218, 229, 185, 174, 161, 153, 94,  33,  25,
    2,   1,   36,  87,  69,  98,  171, 239, 222, 38,  5,   2,   2,   2,   2,   2,   6,   24,
    185, 246, 231, 103, 17,  4,   0,   1,   2,   3,   2,   7,   115, 176, 153, 105, 80,  95,
    0,   27,  39,  44,  1,   2,   16,  20,  17,  40,  126, 49,  0,   16,  126, 79,  17,  0,
    1,   2,   2,   27,  16,  0,   0,   0,   50,  97,  4,   2,   2,   0,   1,   0,   0,   0,
};
constexpr uint8_t kPositiveRotated1[kImagePixels] = {
    100, 142, 178, 100, 150, 188, 104, 154, 190, 104, 154, 180, 103, 153, 192, 103, 153, 192,
    103, 153, 192, 103, 153, 184, 103, 153, 193, 103, 153, 193, 103, 153, 193, 103, 153, 187,
    102, 152, 195, 102, 152, 195, 102, 152, 195, 102, 152, 191, 101, 151, 197, 101, 151, 197,
    101, 151, 197, 101, 151, 194, 100, 150, 199, 100, 150, 199, 100, 150, 199, 100, 150, 198,
    100, 149, 199, 100, 149, 199, 100, 149, 199, 100, 149, 199, 100, 148, 198, 102, 148, 198,
    102, 148, 198, 102, 148, 198, 100, 147, 197, 104, 147, 197, 104, 147, 197, 104, 147, 197,
    100, 146, 196, 106, 146, 196, 106, 146, 196, 106, 146, 196, 100, 146, 196, 107, 146, 196,
    107, 146, 196, 107, 146, 196, 100, 145, 195, 109, 145, 195, 108, 141, 186, 103, 133, 176,
};
constexpr uint8_t kPositiveRotated45[kImagePixels] = {
    0,   0,   19,  152, 167, 101, 137, 172, 168, 27,  0,   0,   0,   20,  93,  145, 181, 167,
    101, 137, 172, 168, 27,  0,   20,  159, 150, 110, 145, 181, 167, 101, 137, 172, 168, 27,
    100, 154, 189, 150, 110, 145, 181, 167, 101, 137, 172, 168, 132, 118, 154, 189, 150, 110,
    145, 181, 167, 101, 137, 172, 198, 132, 118, 154, 189, 150, 110, 145, 181, 167, 101, 137,
    162, 198, 132, 118, 154, 189, 150, 110, 145, 181, 167, 101, 127, 162, 198, 132, 118, 154,
    189, 150, 110, 145, 181, 167, 84,  127, 162, 198, 132, 118, 154, 189, 150, 110, 145, 152,
    13,  84,  127, 162, 198, 132, 118, 154, 189, 150, 93,  19,  0,   13,  84,  127, 162, 198,
    132, 118, 154, 159, 20,  0,   0,   0,   13,  84,  127, 162, 198, 132, 100, 20,  0,   0,
};

TEST(CTGraphImagesTest, Ct8DatasetMatchesReferenceHash) {
  // Ch. 5 CT8 config d3_imgseed1_pomdp_wait: 18 images, image seed 1, noise 0.
  const auto dataset = ComputeRandomSet(1, 18, 0);
  ASSERT_EQ(dataset.size(), 18u * kImagePixels);
  EXPECT_EQ(Sha256Hex(dataset), "e57509e7aaf2f7b2bb86eb1dbb4f2b74adcd33c734fb14e7faf4a6f092ade32a");
}

TEST(CTGraphImagesTest, OtherDepthsMatchSkimageHashes) {
  EXPECT_EQ(Sha256Hex(ComputeRandomSet(1, 66, 0)),
            "f8906cc84663a5a459f5e0b88fc2a081ed35e07e7e6d1fbdff15571cbb5b0c94");  // d5
  EXPECT_EQ(Sha256Hex(ComputeRandomSet(1, 10, 0)),
            "34180eed7a3eb0e827b6b1c9a3e0cd19c73919effe9a080ee37cddd9ae22da4c");  // d2
}

TEST(CTGraphImagesTest, DatasetsOfOneSeedSharePrefixes) {
  const auto d5 = ComputeRandomSet(1, 66, 0);
  for (int count : {5, 10, 18, 34}) {
    const auto smaller = ComputeRandomSet(1, count, 0);
    EXPECT_TRUE(std::equal(smaller.begin(), smaller.end(), d5.begin())) << count;
  }
  // A different seed gives a different dataset.
  EXPECT_NE(ComputeRandomSet(2, 18, 0), ComputeRandomSet(1, 18, 0));
}

TEST(CTGraphImagesTest, ImagesMatchSkimagePixelForPixel) {
  EXPECT_EQ(Image(ComputeRandomSet(7, 3, 0), 2),
            std::vector<uint8_t>(std::begin(kSeed7Image2), std::end(kSeed7Image2)));
  EXPECT_EQ(Image(ComputeRandomSet(2, 4, 0), 3),
            std::vector<uint8_t>(std::begin(kSeed2Image3), std::end(kSeed2Image3)));
  // noise_on_read 4 lowers the high value to 250.
  EXPECT_EQ(Image(ComputeRandomSet(1, 4, 4), 3),
            std::vector<uint8_t>(std::begin(kNoise4Image3), std::end(kNoise4Image3)));
  const auto noise9 = ComputeRandomSet(1, 5, 9);
  const std::vector<uint8_t> row5_of_0(noise9.begin() + 5 * 12, noise9.begin() + 6 * 12);
  EXPECT_EQ(row5_of_0, (std::vector<uint8_t>{85, 93, 99, 18, 9, 3, 0, 0, 0, 118, 122, 122}));
  const auto row3_of_4 = std::vector<uint8_t>(noise9.begin() + 4 * kImagePixels + 3 * 12,
                                              noise9.begin() + 4 * kImagePixels + 4 * 12);
  EXPECT_EQ(row3_of_4, (std::vector<uint8_t>{245, 245, 125, 0, 0, 2, 0, 0, 97, 245, 245, 159}));
}

TEST(CTGraphImagesTest, PixelValuesBeforeRotationAreMultiplesOfHalfHighValue) {
  // With rotation 0 the grid comes out unchanged: {0, 127, 254} blocks of 3×3.
  std::array<double, kImagePixels> grid;
  for (int i = 0; i < kImagePixels; ++i)
    grid[static_cast<size_t>(i)] = ((i / 12 / 3 + i % 12 / 3) % 3) * 127.0;
  std::array<uint8_t, kImagePixels> out;
  RotateToUInt8(grid, 0, out);
  for (int i = 0; i < kImagePixels; ++i) {
    EXPECT_EQ(out[static_cast<size_t>(i)], grid[static_cast<size_t>(i)]);
  }
}

TEST(CTGraphImagesTest, RotationOfNoisyImageMatchesSkimage) {
  // The read path: stored image + integer noise, rotated by a small angle.
  std::array<double, kImagePixels> noisy;
  for (int i = 0; i < kImagePixels; ++i) {
    noisy[static_cast<size_t>(i)] = kNoise4Image3[i] + (i * 7) % 5;
  }
  std::array<uint8_t, kImagePixels> out;
  RotateToUInt8(noisy, 37, out);
  EXPECT_EQ(std::vector<uint8_t>(out.begin(), out.end()),
            std::vector<uint8_t>(std::begin(kNoisyRotated37), std::end(kNoisyRotated37)));
}

TEST(CTGraphImagesTest, ClipRuleForImagesWithoutZeros) {
  // All input pixels > 0: skimage clips to [min, max] unless the output reaches 0, in which
  // case the range widens to include 0.
  std::array<double, kImagePixels> positive;
  for (int i = 0; i < kImagePixels; ++i) positive[static_cast<size_t>(i)] = 100.0 + (i % 3) * 50;
  std::array<uint8_t, kImagePixels> out;
  RotateToUInt8(positive, 1, out);
  EXPECT_EQ(std::vector<uint8_t>(out.begin(), out.end()),
            std::vector<uint8_t>(std::begin(kPositiveRotated1), std::end(kPositiveRotated1)));
  RotateToUInt8(positive, 45, out);
  EXPECT_EQ(std::vector<uint8_t>(out.begin(), out.end()),
            std::vector<uint8_t>(std::begin(kPositiveRotated45), std::end(kPositiveRotated45)));
}

TEST(CTGraphImagesTest, OneHotSet) {
  const auto set = ComputeOneHotSet(16, 0);
  ASSERT_EQ(set.size(), 16u * 17u);
  for (int i = 0; i < 16; ++i) {
    for (int j = 0; j < 17; ++j) {
      EXPECT_EQ(set[static_cast<size_t>(i * 17 + j)], i == j ? 254 : 0) << i << "," << j;
    }
  }
  EXPECT_EQ(ComputeOneHotSet(4, 10)[0], 244);
}

}  // namespace ctgraph_images_test
}  // namespace
}  // namespace neuromod::envs::ctgraph
