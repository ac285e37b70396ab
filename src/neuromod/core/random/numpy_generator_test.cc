// Pins NumpySeedSequence / NumpyPcg64 / NumpyGenerator against numpy 1.24.2. The constants were
// printed by tools/golden/minigrid_numpy_rng.py (run with /usr/bin/python3); see that script for
// the exact numpy calls behind each table.
#include "neuromod/core/random/numpy_generator.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <numeric>
#include <vector>

namespace neuromod {
namespace {
namespace numpy_generator_test {

struct SeedWords {
  uint64_t seed;
  std::array<uint64_t, 4> words;
};

TEST(NumpySeedSequence, GenerateState64MatchesNumpy) {
  const SeedWords cases[] = {
      {0ULL,
       {0xdb2cd7e7b0f478beULL, 0xabf4641a2c71ba49ULL, 0x20c6ed6d9d7b8d41ULL,
        0x2c4099de223c39d4ULL}},
      {1ULL,
       {0x672d8ee56d6791ffULL, 0x8ae19ca14eb1072cULL, 0x4915796d1322fc4aULL,
        0xd0cc2bdcaba049bdULL}},
      {42ULL,
       {0x9f1e2e6dcd540ab7ULL, 0xd57873dc79fb94b6ULL, 0x7d282a1b64d420b7ULL,
        0x336579714692d5ffULL}},
      {860ULL,
       {0xecc10c3747df75a3ULL, 0x3a226a06d68f17f8ULL, 0x720ed5e8bd3858b4ULL,
        0x5d855611ee23aa34ULL}},
      {861ULL,
       {0x3f3d8ed5d03cc2caULL, 0x4b385086b6464ac0ULL, 0x0113e9cbe9e59563ULL,
        0xa79f0b51231a202cULL}},
      {4294967303ULL,
       {0x5c15e68f16073898ULL, 0x473d7918d1803233ULL, 0xf3e9cae3c4907c0fULL,
        0xdd958930099c820fULL}},
      {18446744073709551615ULL,
       {0xaebca151928cad0dULL, 0x119c30448638dc7aULL, 0x1bbb155659e642a7ULL,
        0xa76b11e3e8c4a8f6ULL}},
  };
  for (const auto& c : cases) {
    std::array<uint64_t, 4> got{};
    NumpySeedSequence(c.seed).GenerateState64(got);
    EXPECT_EQ(got, c.words) << "seed " << c.seed;
  }
}

TEST(NumpySeedSequence, ListEntropyAndSpawnKey) {
  const uint32_t entropy[] = {1, 2, 3, 4, 5, 6};  // longer than the pool: exercises the tail mix
  std::array<uint32_t, 8> got{};
  NumpySeedSequence(entropy).GenerateState(got);
  const std::array<uint32_t, 8> want = {0x1d1bca21U, 0xebcd001dU, 0xb202608bU, 0xcfea83a4U,
                                        0xe4fcf5b6U, 0x9b21dd81U, 0x08e2670bU, 0x1b5dd0a3U};
  EXPECT_EQ(got, want);

  const uint32_t seven[] = {7};
  const uint32_t spawn[] = {3};
  std::array<uint32_t, 4> got_spawn{};
  NumpySeedSequence(seven, spawn).GenerateState(got_spawn);
  const std::array<uint32_t, 4> want_spawn = {0xe5035277U, 0x5eb38dc8U, 0xa9dd58eeU, 0xd7ca5babU};
  EXPECT_EQ(got_spawn, want_spawn);
}

TEST(NumpySeedSequence, IntegerEntropyEqualsItsWords) {
  const uint32_t words[] = {7U, 1U};  // 2^32 + 7
  std::array<uint32_t, 4> a{}, b{};
  NumpySeedSequence(words).GenerateState(a);
  NumpySeedSequence(4294967303ULL).GenerateState(b);
  EXPECT_EQ(a, b);
}

struct PcgCase {
  uint64_t seed;
  uint64_t state_hi, state_lo, inc_hi, inc_lo;
  std::array<uint64_t, 4> raw;
};

__uint128_t U128(uint64_t hi, uint64_t lo) { return (static_cast<__uint128_t>(hi) << 64) | lo; }

TEST(NumpyPcg64, SeededStateAndRawOutputsMatchNumpy) {
  const PcgCase cases[] = {
      {0ULL,
       0x1aa1b5345996452dULL,
       0x09585eb7a69561e3ULL,
       0x418ddadb3af71a82ULL,
       0x588133bc447873a9ULL,
       {0xa30febcfd9c2825fULL, 0x4510bdf882d9d721ULL, 0x0a7d3da94ecde8b8ULL,
        0x043b27b61342f01dULL}},
      {1ULL,
       0x9c5b484bfedb756cULL,
       0x2a6e7d6f320fbc7eULL,
       0x922af2da2645f895ULL,
       0xa19857b95740937bULL,
       {0x8306bdf37922e4ffULL, 0xf35196bbc152a866ULL, 0x24e7a4f608ec18cdULL,
        0xf2dab0aed2ac6fd2ULL}},
      {42ULL,
       0xcea44f6798798f2aULL,
       0xacbc7c9d68860ac8ULL,
       0xfa505436c9a8416eULL,
       0x66caf2e28d25abffULL,
       {0xc621fbcd16d92688ULL, 0x705a5661a791ffc1ULL, 0xdbcd12c26eda1624ULL,
        0xb286b60e1600888dULL}},
      {860ULL,
       0x1ae013ad300aa34bULL,
       0xa8283292b883c08eULL,
       0xe41dabd17a70b168ULL,
       0xbb0aac23dc475469ULL,
       {0xd82c2024e587fbbcULL, 0xec0a2fe27da36ab9ULL, 0xe51fa65af496a549ULL,
        0x5e83692ab635f54aULL}},
      {861ULL,
       0xc7922cab130a2ce7ULL,
       0x8fc8b21b73d1c416ULL,
       0x0227d397d3cb2ac7ULL,
       0x4f3e16a246344059ULL,
       {0xdf710ad0d69b5753ULL, 0x47ea65e6fc2391d0ULL, 0x0855ef8e667ae92aULL,
        0x8b7137f994c8e459ULL}},
      {4294967303ULL,
       0xa7fba21d06b67467ULL,
       0x6f08c81beaaf7439ULL,
       0xe7d395c78920f81fULL,
       0xbb2b12601339041fULL,
       {0xc527f515dec95ccdULL, 0x1ca7438de0381decULL, 0x3068b5844246d312ULL,
        0x28f2d3f9382089e3ULL}},
      {18446744073709551615ULL,
       0xddc419442aebde79ULL,
       0x4d8b0a3b048acdb0ULL,
       0x37762aacb3cc854fULL,
       0x4ed623c7d18951edULL,
       {0xae163a7a8c47568fULL, 0xd86659f5f3382359ULL, 0x01e52b195bc2d24aULL,
        0xe5026aaf19a22db1ULL}},
  };
  for (const auto& c : cases) {
    NumpyPcg64 bg(c.seed);
    EXPECT_TRUE(bg.state().state == U128(c.state_hi, c.state_lo)) << "seed " << c.seed;
    EXPECT_TRUE(bg.state().inc == U128(c.inc_hi, c.inc_lo)) << "seed " << c.seed;
    EXPECT_FALSE(bg.state().has_uint32);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(bg.NextUint64(), c.raw[i]) << "seed " << c.seed;
  }
}

TEST(NumpyPcg64, NextUint32BuffersTheHighHalf) {
  const std::pair<uint64_t, std::array<uint32_t, 6>> cases[] = {
      {860ULL, {0xe587fbbcU, 0xd82c2024U, 0x7da36ab9U, 0xec0a2fe2U, 0xf496a549U, 0xe51fa65aU}},
      {861ULL, {0xd69b5753U, 0xdf710ad0U, 0xfc2391d0U, 0x47ea65e6U, 0x667ae92aU, 0x0855ef8eU}},
  };
  for (const auto& [seed, want] : cases) {
    NumpyPcg64 bg(seed);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(bg.NextUint32(), want[i]) << "seed " << seed;
  }
}

TEST(NumpyPcg64, NextUint64DoesNotConsumeTheBufferedHalf) {
  NumpyPcg64 bg(5);
  EXPECT_EQ(bg.NextUint32(), 0xabb8e5a8U);
  EXPECT_EQ(bg.NextUint64(), 0xced5352505cc99f5ULL);
  EXPECT_EQ(bg.NextUint32(), 0xce14abeeU);  // the high half buffered by the first call
  EXPECT_EQ(bg.NextUint32(), 0x7806adc0U);
}

TEST(NumpyPcg64, StateRoundTrip) {
  NumpyPcg64 a(123);
  a.NextUint32();
  const NumpyPcg64::State saved = a.state();
  const uint64_t x = a.NextUint64();
  const uint32_t y = a.NextUint32();
  NumpyPcg64 b(0);
  b.set_state(saved);
  EXPECT_EQ(b.NextUint64(), x);
  EXPECT_EQ(b.NextUint32(), y);
}

TEST(NumpyGenerator, IntegersMatchNumpy) {
  const int64_t ns[] = {1,
                        2,
                        3,
                        5,
                        7,
                        1,
                        10,
                        100,
                        1000,
                        2147483659LL,
                        4294967296LL,
                        4294967297LL,
                        4611686018427387907LL,
                        1,
                        6};
  const std::pair<uint64_t, std::array<int64_t, 15>> cases[] = {
      {0ULL,
       {0, 1, 1, 2, 1, 0, 3, 4, 75, 1746484548LL, 2789219406LL, 2605480818LL, 3364209090780767891LL,
        0, 5}},
      {860ULL,
       {0, 1, 2, 2, 6, 0, 9, 89, 711, 1308557568LL, 1705945770LL, 384630001LL, 56628510697925242LL,
        0, 1}},
      {861ULL,
       {0, 1, 2, 4, 1, 0, 4, 3, 581, 690758551LL, 3804738497LL, 3709189213LL, 3538434552261912457LL,
        0, 4}},
  };
  for (const auto& [seed, want] : cases) {
    NumpyGenerator g(seed);
    for (size_t i = 0; i < 15; ++i) EXPECT_EQ(g.Integers(0, ns[i]), want[i]) << "seed " << seed;
  }
  NumpyGenerator g3(3);
  const int64_t want3[] = {6, -4, -3, -2, -3, 6, 7, 3};
  for (int64_t w : want3) EXPECT_EQ(g3.Integers(-5, 9), w);
}

TEST(NumpyGenerator, ShuffleAndChoiceMatchNumpy) {
  struct Case {
    uint64_t seed;
    std::vector<int> s2, s6, s10, choices;
  };
  const Case cases[] = {
      {0ULL, {0, 1}, {3, 2, 5, 4, 0, 1}, {3, 2, 0, 5, 4, 7, 1, 9, 8, 6}, {3, 6, 4, 2, 5}},
      {860ULL, {1, 0}, {3, 0, 5, 2, 1, 4}, {6, 3, 9, 5, 1, 0, 7, 2, 4, 8}, {4, 4, 2, 2, 2}},
      {861ULL, {0, 1}, {1, 4, 3, 2, 5, 0}, {6, 7, 3, 0, 5, 4, 2, 1, 8, 9}, {5, 5, 5, 3, 3}},
  };
  for (const auto& c : cases) {
    NumpyGenerator g(c.seed);
    auto shuffled = [&g](int n) {
      std::vector<int> v(static_cast<size_t>(n));
      std::iota(v.begin(), v.end(), 0);
      g.Shuffle(std::span<int>(v));
      return v;
    };
    EXPECT_TRUE(shuffled(0).empty());
    EXPECT_EQ(shuffled(1), std::vector<int>{0});
    EXPECT_EQ(shuffled(2), c.s2) << "seed " << c.seed;
    EXPECT_EQ(shuffled(6), c.s6) << "seed " << c.seed;
    EXPECT_EQ(shuffled(10), c.s10) << "seed " << c.seed;
    for (int want : c.choices) EXPECT_EQ(g.ChoiceRange(2, 7), want) << "seed " << c.seed;
  }
}

TEST(NumpyGenerator, RangeOfOneValueDrawsNothing) {
  NumpyGenerator g(9);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(g.ChoiceRange(4, 5), 4);
  EXPECT_EQ(g.bit_generator().NextUint64(), 0xdec8a6de6bea8721ULL);  // PCG64(9)'s first output
  EXPECT_EQ(NumpyPcg64(9).NextUint64(), 0xdec8a6de6bea8721ULL);
}

TEST(NumpyGenerator, RandomDoublesMatchNumpy) {
  NumpyGenerator g(860);
  EXPECT_DOUBLE_EQ(g.Random(), 0.8444233026580433);
  EXPECT_DOUBLE_EQ(g.Random(), 0.9220304420429223);
  EXPECT_DOUBLE_EQ(g.Random(), 0.89501418800918);
}

}  // namespace numpy_generator_test
}  // namespace
}  // namespace neuromod
