#include "neuromod/rl/advantages.h"

#include <gtest/gtest.h>

#include <vector>

namespace neuromod::rl {
namespace {
namespace advantages_test {

// One column, T = 3, γ = 0.5, τ = 0.5, episode ends after step 1 (c = 1, 0, 1).
struct Fixture {
  std::vector<float> r{1.0f, 2.0f, 4.0f};
  std::vector<float> c{1.0f, 0.0f, 1.0f};
  std::vector<float> v{0.5f, 1.0f, 2.0f, 8.0f};  // V(s_0..s_3)
  AdvantageInputs Inputs() const {
    AdvantageInputs in;
    in.steps = 3;
    in.columns = 1;
    in.rewards = r.data();
    in.continues = c.data();
    in.values = v.data();
    return in;
  }
};

TEST(Advantages, GaeAgainstHandValues) {
  Fixture f;
  AdvantageOptions o;
  o.gamma = 0.5;
  o.tau = 0.5;
  std::vector<float> ret(3), adv(3);
  ComputeReturnsAndAdvantages(f.Inputs(), o, ret.data(), adv.data());
  // R_2 = 4 + 0.5·8 = 8; R_1 = 2 + 0 = 2; R_0 = 1 + 0.5·2 = 2.
  EXPECT_FLOAT_EQ(ret[2], 8.0f);
  EXPECT_FLOAT_EQ(ret[1], 2.0f);
  EXPECT_FLOAT_EQ(ret[0], 2.0f);
  // δ_2 = 4 + 0.5·8 − 2 = 6; δ_1 = 2 − 1 = 1; δ_0 = 1 + 0.5·1 − 0.5 = 1.
  // A_2 = 6; A_1 = 1 + 0.25·0·6 = 1; A_0 = 1 + 0.25·1 = 1.25.
  EXPECT_FLOAT_EQ(adv[2], 6.0f);
  EXPECT_FLOAT_EQ(adv[1], 1.0f);
  EXPECT_FLOAT_EQ(adv[0], 1.25f);
}

TEST(Advantages, WithoutGaeAdvantageIsReturnMinusValue) {
  Fixture f;
  AdvantageOptions o;
  o.gamma = 0.5;
  o.use_gae = false;
  std::vector<float> ret(3), adv(3);
  ComputeReturnsAndAdvantages(f.Inputs(), o, ret.data(), adv.data());
  for (int t = 0; t < 3; ++t) EXPECT_FLOAT_EQ(adv[t], ret[t] - f.v[t]);
}

TEST(Advantages, TruncationBootstrapsFromTheFinalObservationValue) {
  Fixture f;
  // Step 1 was cut by a time limit: V(final obs) = 3 is bootstrapped instead of stopping at 0.
  std::vector<float> u{0.0f, 3.0f, 0.0f};
  AdvantageInputs in = f.Inputs();
  in.truncation_values = u.data();
  AdvantageOptions o;
  o.gamma = 0.5;
  o.tau = 0.5;
  std::vector<float> ret(3), adv(3);
  ComputeReturnsAndAdvantages(in, o, ret.data(), adv.data());
  // R_1 = 2 + 0.5·3 = 3.5; R_0 = 1 + 0.5·3.5 = 2.75. δ_1 = 2 + 1.5 − 1 = 2.5, A_1 = 2.5;
  // δ_0 = 1, A_0 = 1 + 0.25·2.5 = 1.625.
  EXPECT_FLOAT_EQ(ret[1], 3.5f);
  EXPECT_FLOAT_EQ(ret[0], 2.75f);
  EXPECT_FLOAT_EQ(adv[1], 2.5f);
  EXPECT_FLOAT_EQ(adv[0], 1.625f);
  // Zero truncation values give the reference numbers exactly.
  std::vector<float> zeros(3, 0.0f), ret0(3), adv0(3), ret1(3), adv1(3);
  in.truncation_values = zeros.data();
  ComputeReturnsAndAdvantages(in, o, ret0.data(), adv0.data());
  ComputeReturnsAndAdvantages(f.Inputs(), o, ret1.data(), adv1.data());
  EXPECT_EQ(ret0, ret1);
  EXPECT_EQ(adv0, adv1);
}

TEST(Advantages, ColumnsAreIndependent) {
  // Two columns laid out time-major; column 1 is column 0 of the fixture.
  std::vector<float> r{9, 1, 9, 2, 9, 4}, c{0, 1, 0, 0, 0, 1}, v{0, 0.5f, 0, 1, 0, 2, 0, 8};
  AdvantageInputs in;
  in.steps = 3;
  in.columns = 2;
  in.rewards = r.data();
  in.continues = c.data();
  in.values = v.data();
  AdvantageOptions o;
  o.gamma = 0.5;
  o.tau = 0.5;
  std::vector<float> ret(6), adv(6);
  ComputeReturnsAndAdvantages(in, o, ret.data(), adv.data());
  EXPECT_FLOAT_EQ(adv[1], 1.25f);
  EXPECT_FLOAT_EQ(adv[0], 9.0f);  // column 0: every step terminal, A = r − V
}

TEST(Advantages, MaskedWeightedNormalizeAgainstHandValues) {
  // Valid entries 1, 3 (mask 1), one padded entry (mask 0).
  const std::vector<float> a{1.0f, 3.0f, 100.0f}, m{1.0f, 1.0f, 0.0f};
  std::vector<float> out(3);
  MaskedWeightedNormalize(a.data(), m.data(), 3, out.data());
  // μ = 2; o = (−1, 1, −2); σ = sqrt((1 + 1) / 2) = 1.
  EXPECT_NEAR(out[0], -1.0f, 1e-6);
  EXPECT_NEAR(out[1], 1.0f, 1e-6);
  EXPECT_NEAR(out[2], -2.0f, 1e-6);  // padding keeps the reference's value A·m − μ (over σ)
}

}  // namespace advantages_test
}  // namespace
}  // namespace neuromod::rl
