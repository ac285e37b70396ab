#include "neuromod/evolution/ga.h"

#include <gtest/gtest.h>

#include "neuromod/core/error.h"
#include "neuromod/evolution/communicator.h"

namespace neuromod::evolution {
namespace {
namespace ga_test {

const std::vector<double> kFitness{0.1, 0.5, 0.3, 0.9, 0.2, 0.8, 0.4, 0.4, 0.7, 0.6, 0.0, 0.3};

TEST(Selection, OffsetSegmentsAndElite) {
  // Winners for each offset r, by hand (segments of 5, the last cut at 12):
  //   r=0: [0,5)→3 [5,10)→5 [10,12)→11    r=1: [1,6)→3 [6,11)→8 [11,12)→11
  //   r=2: [2,7)→3 [7,12)→8               r=3: [3,8)→3 [8,12)→8
  //   r=4: [4,9)→5 [9,12)→9
  const std::vector<std::vector<int>> expected{{3, 5, 11}, {3, 8, 11}, {3, 8}, {3, 8}, {5, 9}};
  std::vector<bool> seen(5, false);
  Rng rng(11);
  for (int i = 0; i < 100; ++i) {
    const Selection s = SelectParents(kFitness, 5, true, rng);
    ASSERT_GE(s.offset, 0);
    ASSERT_LT(s.offset, 5);
    seen[static_cast<size_t>(s.offset)] = true;
    EXPECT_EQ(s.winners, expected[static_cast<size_t>(s.offset)]) << "offset " << s.offset;
    EXPECT_EQ(s.elite, 3);
  }
  for (bool b : seen) EXPECT_TRUE(b);
  EXPECT_EQ(SelectParents(kFitness, 5, false, rng).elite, -1);
}

TEST(Selection, TiesGoToTheFirstIndexInFloat32) {
  // 0.3 and 0.3 + 1e−12 are equal in float32: the first wins.
  const std::vector<double> f{0.3, 0.3 + 1e-12, 0.3, 0.3, 0.3};
  Rng rng(0);
  for (int i = 0; i < 20; ++i) {
    const Selection s = SelectParents(f, 5, true, rng);
    EXPECT_EQ(s.elite, 0);
    EXPECT_EQ(s.winners.front(), s.offset);
  }
}

TEST(Reproduction, PlanWithOffsetElitismAndTruncation) {
  // Offset 2, winners 3 and 8, elite 3, population 12, no crossover. Children in order:
  // c0←0, c1←1, c2..c6←3, c7..c11←8; the elite goes in before child 3 (its own index); the
  // list (13) is cut to 12, which drops c11.
  const Selection s{2, {3, 8}, 3};
  Rng rng(5);
  const auto plan = PlanNextGeneration(s, 12, 5, 0.0, rng);
  ASSERT_EQ(plan.size(), 12u);
  const std::vector<int> parents{0, 1, 3, 3, 3, 3, 3, 3, 8, 8, 8, 8};
  for (size_t i = 0; i < plan.size(); ++i) {
    EXPECT_EQ(plan[i].parent, parents[i]) << i;
    EXPECT_EQ(plan[i].elite, i == 3) << i;
    EXPECT_EQ(plan[i].partner, -1);
  }
  // With crossover probability 1 every non-elite child has a partner in [0, 12).
  const auto crossed = PlanNextGeneration(s, 12, 5, 1.0, rng);
  for (const auto& c : crossed) {
    if (c.elite) continue;
    EXPECT_GE(c.partner, 0);
    EXPECT_LT(c.partner, 12);
  }
}

TEST(Reproduction, EliteIsUnchangedAndChildrenAreMutated) {
  GaOptions o;
  o.population = 10;
  o.num_inputs = 2;
  const auto parents = InitialPopulation(o, 1);
  EXPECT_EQ(MakeChild({4, -1, true}, parents, o, 9), parents[4]);
  const Genome clone = MakeChild({4, -1, false}, parents, o, 9);
  EXPECT_NE(clone.weights, parents[4].weights);                // P = 180 moves every gene a little
  EXPECT_EQ(clone, MakeChild({4, -1, false}, parents, o, 9));  // own stream: reproducible
}

TEST(Options, PopulationSmallerThanASegmentIsRejected) {
  GaOptions o;
  o.population = 4;
  try {
    ValidateGaOptions(o);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("population 4"), std::string::npos) << e.what();
  }
  o.population = 5;
  EXPECT_NO_THROW(ValidateGaOptions(o));
}

// Rank blocks cover the population contiguously, in rank order, sizes differing by at most 1.
TEST(Communicator, BlocksPartitionThePopulation) {
  class Fake : public Communicator {
   public:
    explicit Fake(int size) : size_(size) {}
    int size() const override { return size_; }

   private:
    int size_;
  };
  for (int ranks = 1; ranks <= 4; ++ranks) {
    Fake comm(ranks);
    for (int n : {1, 5, 23, 600}) {
      int next = 0;
      for (int r = 0; r < ranks; ++r) {
        const auto [begin, end] = comm.BlockOf(r, n);
        EXPECT_EQ(begin, next);
        EXPECT_LE(end - begin, n / ranks + 1);
        EXPECT_GE(end - begin, n / ranks);
        next = end;
      }
      EXPECT_EQ(next, n);
    }
  }
  EXPECT_EQ(Fake(2).BlockOf(0, 23), std::make_pair(0, 11));  // 23·0/2, 23·1/2
}

}  // namespace ga_test
}  // namespace
}  // namespace neuromod::evolution
