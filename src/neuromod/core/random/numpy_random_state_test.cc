// Golden values generated with numpy 1.24 (`np.random.RandomState`).
#include "neuromod/core/random/numpy_random_state.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "neuromod/core/error.h"

namespace neuromod {
namespace {
namespace numpy_random_state_test {

TEST(NumpyRandomStateTest, SeedingMatchesNumpyState) {
  // RandomState(s).get_state()[1]: key[0], key[1], key[2], key[623]; pos 624.
  struct Case {
    uint32_t seed;
    std::array<uint32_t, 4> key;
  };
  const Case cases[] = {{0, {0U, 1U, 1812433255U, 1796872496U}},
                        {1, {1U, 1812433254U, 3713160357U, 2069268389U}},
                        {5489, {5489U, 1301868182U, 2938499221U, 79981964U}},
                        {4294967295U, {4294967295U, 1340201581U, 3941791902U, 3413567280U}}};
  for (const auto& c : cases) {
    NumpyRandomState rs(c.seed);
    EXPECT_EQ(rs.state().key[0], c.key[0]) << c.seed;
    EXPECT_EQ(rs.state().key[1], c.key[1]) << c.seed;
    EXPECT_EQ(rs.state().key[2], c.key[2]) << c.seed;
    EXPECT_EQ(rs.state().key[623], c.key[3]) << c.seed;
    EXPECT_EQ(rs.state().pos, 624);
  }
}

TEST(NumpyRandomStateTest, Raw32BitOutputs) {
  // RandomState(s).randint(0, 2**32, 5, dtype=np.uint64): one raw 32-bit draw each.
  struct Case {
    uint32_t seed;
    std::array<uint32_t, 5> values;
  };
  const Case cases[] = {
      {0, {2357136044U, 2546248239U, 3071714933U, 3626093760U, 2588848963U}},
      {1, {1791095845U, 4282876139U, 3093770124U, 4005303368U, 491263U}},
      {5489, {3499211612U, 581869302U, 3890346734U, 3586334585U, 545404204U}},
      {4294967295U, {419326371U, 479346978U, 3918654476U, 2416749639U, 3388880820U}}};
  for (const auto& c : cases) {
    NumpyRandomState rs(c.seed);
    for (uint32_t v : c.values) EXPECT_EQ(rs.NextUInt32(), v) << c.seed;
  }
}

TEST(NumpyRandomStateTest, RandIntSmallRanges) {
  NumpyRandomState rs(1);
  std::vector<int64_t> cells(16);
  rs.RandInt(0, 3, cells);  // the first CT-graph image's grid
  EXPECT_EQ(cells, (std::vector<int64_t>{1, 0, 0, 1, 1, 0, 0, 1, 0, 1, 0, 2, 1, 2, 0, 2}));
  EXPECT_EQ(rs.RandInt(0, 359), 357);  // ... and its rotation

  NumpyRandomState rs42(42);
  std::vector<int64_t> values(8);
  rs42.RandInt(-5, 1000, values);
  EXPECT_EQ(values, (std::vector<int64_t>{97, 430, 855, 265, 101, 66, 695, 15}));
}

TEST(NumpyRandomStateTest, SingleValueRangeConsumesNothing) {
  NumpyRandomState rs(42);
  std::vector<int64_t> zeros(5);
  rs.RandInt(0, 1, zeros);
  EXPECT_EQ(zeros, std::vector<int64_t>(5, 0));
  std::vector<int64_t> next(3);
  rs.RandInt(0, 10, next);
  EXPECT_EQ(next, (std::vector<int64_t>{6, 3, 7}));
}

TEST(NumpyRandomStateTest, RandIntWideRanges) {
  NumpyRandomState rs(7);
  const int64_t expected40[] = {752595690692LL, 108744157686LL, 291964244179LL, 650496783975LL};
  for (int64_t v : expected40) EXPECT_EQ(rs.RandInt(0, int64_t{1} << 40), v);

  NumpyRandomState rs62(7);
  const int64_t big = int64_t{1} << 62;
  const int64_t expected62[] = {-3204046499487750972LL, 551904368352831990LL,
                                3475536756154880211LL};
  for (int64_t v : expected62) EXPECT_EQ(rs62.RandInt(-big, big), v);

  NumpyRandomState rs32(9);  // range exactly 2^32 - 1: 32-bit path
  const int64_t expected32[] = {44556670, 1565348188, 2155534974LL};
  for (int64_t v : expected32) EXPECT_EQ(rs32.RandInt(0, int64_t{1} << 32), v);
}

TEST(NumpyRandomStateTest, RandIntRejectsEmptyRange) {
  NumpyRandomState rs(0);
  EXPECT_THROW(rs.RandInt(3, 3), UsageError);
}

TEST(NumpyRandomStateTest, RandomSample) {
  NumpyRandomState rs(3);
  EXPECT_EQ(rs.RandomSample(), 0x1.1a022ec486c1ap-1);
  EXPECT_EQ(rs.RandomSample(), 0x1.6a9259f5c1b9ap-1);
  EXPECT_EQ(rs.RandomSample(), 0x1.29e2ee8f87b1ep-2);
  EXPECT_EQ(rs.RandomSample(), 0x1.058b32246f98cp-1);
}

TEST(NumpyRandomStateTest, StandardNormalPolarWithCache) {
  NumpyRandomState rs(3);
  const double expected[] = {0x1.c9e38e3e13df2p+0, 0x1.befc703152c8ap-2, 0x1.8b40edd841de6p-4,
                             -0x1.dd0ddb9948fd7p+0, -0x1.1c0ba72861dcdp-2};
  for (double v : expected) EXPECT_DOUBLE_EQ(rs.StandardNormal(), v);

  // The cached second value survives an interleaved uniform draw, as in numpy.
  NumpyRandomState mixed(3);
  EXPECT_DOUBLE_EQ(mixed.StandardNormal(), 0x1.c9e38e3e13df2p+0);
  EXPECT_EQ(mixed.RandomSample(), 0x1.29e2ee8f87b1ep-2);
  EXPECT_DOUBLE_EQ(mixed.StandardNormal(), 0x1.befc703152c8ap-2);
}

TEST(NumpyRandomStateTest, StateRoundTripAndReseed) {
  NumpyRandomState a(11);
  for (int i = 0; i < 700; ++i) a.NextUInt32();  // crosses a regeneration
  a.StandardNormal();
  NumpyRandomState b(0);
  b.set_state(a.state());
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.NextUInt32(), b.NextUInt32());
  EXPECT_EQ(a.StandardNormal(), b.StandardNormal());
  a.Seed(1);
  EXPECT_EQ(a.NextUInt32(), 1791095845U);
  EXPECT_FALSE(a.state().has_gauss);
}

}  // namespace numpy_random_state_test
}  // namespace
}  // namespace neuromod
