#include "neuromod/evolution/network.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace neuromod::evolution {
namespace {
namespace network_test {

// One input, the bias, the output (standard) and one modulatory neuron:
// rows [input, bias, out, mod], targets [out, mod].
Genome ThreeNeuronGenome() {
  Genome g = ZeroGenome(/*num_inputs=*/1, /*num_outputs=*/1, /*standard=*/0, /*modulatory=*/1);
  g.weight(0, 0) = 0.5;                // input → out: 10·0.5³ = 1.25
  g.weight(1, 0) = -0.5;               // bias → out: −1.25
  g.weight(1, 1) = 0.5;                // bias → mod: 1.25
  g.weight(3, 0) = 0.5;                // mod → out: 1.25 (a modulatory connection)
  g.rule = {1.0, 0.0, 0.5, 0.0, 0.5};  // A = 1, B = 0, C = 0.125, D = 0, η = 12.5
  return g;
}

TEST(Phenotype, CubicMappingAndThresholds) {
  // 10·g³ with |W| < 0.1 cut: the threshold gene is 0.01^(1/3) = 0.21544.
  EXPECT_EQ(PhenotypeWeight(0.215), 0.0f);               // 10·0.215³ = 0.09938
  EXPECT_NEAR(PhenotypeWeight(0.216), 0.1007770, 1e-6);  // 10·0.216³
  EXPECT_NEAR(PhenotypeWeight(-0.216), -0.1007770, 1e-6);
  EXPECT_FLOAT_EQ(PhenotypeWeight(1.0), 10.0f);
  EXPECT_FLOAT_EQ(PhenotypeWeight(-0.5), -1.25f);
  // A..D = g³ with |·| < 0.01 cut (the code's 0.01, not its comment's 0.1).
  EXPECT_EQ(RuleCoefficient(0.215), 0.0f);  // 0.009938
  EXPECT_NEAR(RuleCoefficient(0.216), 0.01007770, 1e-7);
  EXPECT_FLOAT_EQ(RuleCoefficient(-1.0), -1.0f);
  // η = 100·g³, never zeroed, clipped to ±100.
  EXPECT_NEAR(LearningRate(0.1), 0.1, 1e-6);
  EXPECT_NEAR(LearningRate(0.05), 0.0125, 1e-7);
  EXPECT_FLOAT_EQ(LearningRate(-1.0), -100.0f);

  const Phenotype p = MakePhenotype(ThreeNeuronGenome());
  EXPECT_EQ(p.rows, 4);
  EXPECT_EQ(p.targets, 2);
  EXPECT_EQ(p.stride, 8);
  EXPECT_FLOAT_EQ(p.weight(0, 0), 1.25f);
  EXPECT_FLOAT_EQ(p.weight(1, 0), -1.25f);
  EXPECT_FLOAT_EQ(p.weight(2, 0), 0.0f);
  EXPECT_EQ(p.active[0], 1.0f);
  EXPECT_EQ(p.active[2 * 8], 0.0f);  // out → out absent
  EXPECT_EQ(p.standard_source, (std::vector<float>{1, 1, 1, 0}));
  EXPECT_FLOAT_EQ(p.a, 1.0f);
  EXPECT_FLOAT_EQ(p.b, 0.0f);
  EXPECT_FLOAT_EQ(p.c, 0.125f);
  EXPECT_FLOAT_EQ(p.eta, 12.5f);
  EXPECT_TRUE(p.plastic);
  // Without a modulatory neuron (or with plasticity off) nothing is plastic.
  EXPECT_FALSE(MakePhenotype(ZeroGenome(1, 1, 2, 0)).plastic);
  EXPECT_FALSE(MakePhenotype(ThreeNeuronGenome(), /*plasticity=*/false).plastic);
}

TEST(Network, ThreeNeuronDynamicsMatchHandComputation) {
  const Phenotype p = MakePhenotype(ThreeNeuronGenome());
  Network net(4);
  net.Reset(p);
  const float input = 0.8f;
  const std::vector<float> no_noise(4, 0.0f);
  // Pass 1, x = [0.8, 1, 0, 0]: a_out = 1.25·0.8 − 1.25 = −0.25 → o_out = tanh(−0.125);
  // a_mod = 1.25 → o_mod = tanh(0.625); m_out = 1.25·o_mod_prev = 0 → no weight change.
  net.Pass(&input, no_noise.data());
  EXPECT_NEAR(net.outputs()[0], -0.1243530, 1e-6);
  EXPECT_NEAR(net.outputs()[1], 0.5545997, 1e-6);
  EXPECT_FLOAT_EQ(net.weight(0, 0), 1.25f);
  EXPECT_FLOAT_EQ(net.weight(1, 0), -1.25f);
  // Pass 2, x = [0.8, 1, −0.124353, 0.554600]: a_out = −0.25 again; m_out = 1.25·0.554600 =
  // 0.693250 → mod_out = tanh(0.346625) = 0.333379. With o = −0.124353:
  // u = mod·η·(A·o + B) = −0.518208, v = mod·η·(C·o + D) = −0.064776;
  // W(in→out) = 1.25 + 0.8·u + v = 0.770657; W(bias→out) = −1.25 + u + v = −1.832984;
  // out→out is absent (stays 0); mod→out has a modulatory source (fixed at 1.25);
  // mod_mod = tanh(0) = 0, so the mod neuron's inputs do not change.
  net.Pass(&input, no_noise.data());
  EXPECT_NEAR(net.outputs()[0], -0.1243530, 1e-6);
  EXPECT_NEAR(net.modulation()[0], 0.3333789, 1e-6);
  EXPECT_NEAR(net.modulation()[1], 0.0, 1e-7);
  EXPECT_NEAR(net.weight(0, 0), 0.7706573, 2e-6);
  EXPECT_NEAR(net.weight(1, 0), -1.8329843, 2e-6);
  EXPECT_EQ(net.weight(2, 0), 0.0f);
  EXPECT_FLOAT_EQ(net.weight(3, 0), 1.25f);
  EXPECT_FLOAT_EQ(net.weight(1, 1), 1.25f);
  EXPECT_EQ(net.weight(0, 1), 0.0f);
  // Reset restores the born phenotype and zero outputs.
  net.Reset(p);
  EXPECT_FLOAT_EQ(net.weight(0, 0), 1.25f);
  EXPECT_EQ(net.outputs()[0], 0.0f);
}

TEST(Network, NoiseIsAddedToTheSourceValues) {
  const Phenotype p = MakePhenotype(ThreeNeuronGenome());
  Network net(4);
  net.Reset(p);
  const float input = 0.8f;
  // Noise 0.1 on the input row only: a_out = 1.25·0.9 − 1.25 = −0.125 → o = tanh(−0.0625).
  const std::vector<float> noise{0.1f, 0.0f, 0.0f, 0.0f};
  net.Pass(&input, noise.data());
  EXPECT_NEAR(net.outputs()[0], std::tanh(-0.0625), 1e-6);
}

TEST(Network, WeightsAreClippedToTen) {
  Genome g = ThreeNeuronGenome();
  g.rule = {0.0, 0.0, 0.0, 1.0, 1.0};  // D = 1, η = 100: ΔW = mod·100 on every live connection
  const Phenotype p = MakePhenotype(g);
  Network net(4);
  net.Reset(p);
  const float input = 0.8f;
  const std::vector<float> no_noise(4, 0.0f);
  for (int i = 0; i < 3; ++i) net.Pass(&input, no_noise.data());
  // mod_out ≈ 0.33 > 0, so in→out grows by ~33 per pass and saturates at 10.
  EXPECT_EQ(net.weight(0, 0), 10.0f);
  EXPECT_EQ(net.weight(1, 0), 10.0f);
  EXPECT_EQ(net.weight(2, 0), 0.0f);  // absent stays absent
}

TEST(Network, StepUsesPassesAndDiscretisesAtThirds) {
  EXPECT_EQ(DiscreteAction(0.34f), 2);
  // Compared in double like the reference's `output > 0.33`: 0.33 itself waits, the float 0.33f
  // (0.33000001) is above it.
  EXPECT_EQ(DiscreteAction(0.33), 0);
  EXPECT_EQ(DiscreteAction(-0.33), 0);
  EXPECT_EQ(DiscreteAction(0.33f), 2);
  EXPECT_EQ(DiscreteAction(-0.33f), 1);
  EXPECT_EQ(DiscreteAction(-0.331f), 1);
  const Phenotype p = MakePhenotype(ThreeNeuronGenome());
  Network a(4), b(4);
  a.Reset(p);
  b.Reset(p);
  Rng ra(5), rb(5);
  const float input = 0.8f;
  const float y = a.Step(&input, 5, 0.0f, ra);
  for (int i = 0; i < 5; ++i) b.Step(&input, 1, 0.0f, rb);
  EXPECT_EQ(y, b.outputs()[0]);  // noise 0: the output is o_out after 5 passes
}

TEST(Noise, UniformWithinAmplitude) {
  Rng rng(1);
  std::vector<float> v(10001);
  FillUniformNoise(rng, 0.001f, v.data(), static_cast<int>(v.size()));
  double sum = 0;
  for (float x : v) {
    ASSERT_GE(x, -0.001f);
    ASSERT_LT(x, 0.001f);
    sum += x;
  }
  EXPECT_NEAR(sum / v.size(), 0.0, 3e-5);  // sd of the mean: 0.001/√3/100 = 5.8e-6
}

TEST(Tanh, WithinFourUlpOfLibm) {
  for (float x = -12.0f; x <= 12.0f; x += 0.000731f) {
    const float expected = std::tanh(x);
    ASSERT_NEAR(Tanh(x), expected,
                4.0f * std::abs(std::nextafter(expected, 2.0f) - expected) + 1e-30f)
        << x;
  }
  EXPECT_EQ(Tanh(0.0f), 0.0f);
  EXPECT_EQ(Tanh(20.0f), 1.0f);
  EXPECT_EQ(Tanh(-20.0f), -1.0f);
}

}  // namespace network_test
}  // namespace
}  // namespace neuromod::evolution
