#include "neuromod/nn/nm_linear.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::nn {
namespace {
namespace nm_linear_test {

at::Generator Gen(uint64_t seed) { return at::make_generator<at::CPUGeneratorImpl>(seed); }

// The hand-worked layer: in 2, out 2, nm 1, x = [1, 2].
//   a   = W_s x + b_s = [1 − 2 + 0.5, 0.5 + 1 − 1]        = [−0.5, 0.5]
//   q   = W_g x + b_g = 1 + 2 − 1 = 2,  h_m = 2
//   u   = W_m h_m + b_m = [−1, 0.5]
//   soft g = tanh(u) = [−0.7615942, 0.4621172];  hard g = [−1, 1]
struct HandLayer {
  NMLinearParameters p;
  torch::Tensor x = torch::tensor({{1.0, 2.0}}, torch::kFloat64);
  HandLayer() {
    auto opt = torch::TensorOptions().dtype(torch::kFloat64).requires_grad(true);
    p.std_weight = torch::tensor({{1.0, -1.0}, {0.5, 0.5}}, opt);
    p.std_bias = torch::tensor({0.5, -1.0}, opt);
    p.in_nm_weight = torch::tensor({{1.0, 1.0}}, opt);
    p.in_nm_bias = torch::tensor({-1.0}, opt);
    p.out_nm_weight = torch::tensor({{-0.5}, {0.25}}, opt);
    p.out_nm_bias = torch::tensor({0.0, 0.0}, opt);
  }
  // L = y·[1, 2]; returns the gradients in the order of the six parameters.
  std::vector<torch::Tensor> Gradients(NMGate gate, HardGateGradient grad) {
    const auto act = NMLinearForward(x, p, gate, grad);
    const auto loss = (act.y * torch::tensor({{1.0, 2.0}}, torch::kFloat64)).sum();
    return torch::autograd::grad({loss}, {p.std_weight, p.std_bias, p.in_nm_weight, p.in_nm_bias,
                                          p.out_nm_weight, p.out_nm_bias});
  }
};

constexpr double kTanh1 = 0.76159415595576489;     // tanh(1)
constexpr double kTanhHalf = 0.46211715726000974;  // tanh(0.5)

void ExpectNear(const torch::Tensor& t, std::vector<double> expected, double tol = 1e-12) {
  const auto flat = t.reshape({-1}).to(torch::kFloat64).contiguous();
  ASSERT_EQ(flat.numel(), static_cast<int64_t>(expected.size()));
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(flat[static_cast<int64_t>(i)].item<double>(), expected[i], tol) << i;
  }
}

TEST(NMLinear, SoftGateForward) {
  HandLayer l;
  const auto act = NMLinearForward(l.x, l.p, NMGate::kSoft, HardGateGradient::kZero);
  ExpectNear(act.a, {-0.5, 0.5});
  ExpectNear(act.h_m, {2.0});
  ExpectNear(act.g, {-kTanh1, kTanhHalf});
  // y = ReLU(a ⊙ g) = [0.5·tanh(1), 0.5·tanh(0.5)] = [0.3807971, 0.2310586]
  ExpectNear(act.y, {0.5 * kTanh1, 0.5 * kTanhHalf});
}

TEST(NMLinear, HardGateForwardIsTheSignWithSignOfZeroOne) {
  HandLayer l;
  auto act = NMLinearForward(l.x, l.p, NMGate::kHard, HardGateGradient::kZero);
  ExpectNear(act.g, {-1.0, 1.0});
  ExpectNear(act.y, {0.5, 0.5});  // ReLU([−0.5·−1, 0.5·1])
  // b_m = [1, −0.5] makes u = [0, 0]: tanh(0) = 0 and the gate is 1, not 0.
  {
    torch::NoGradGuard no_grad;
    l.p.out_nm_bias.copy_(torch::tensor({1.0, -0.5}, torch::kFloat64));
  }
  act = NMLinearForward(l.x, l.p, NMGate::kHard, HardGateGradient::kZero);
  ExpectNear(act.g, {1.0, 1.0});
  ExpectNear(act.y, {0.0, 0.5});  // ReLU([−0.5, 0.5])
}

TEST(NMLinear, HardGateGivesExactlyZeroGradientToTheModulatoryBranch) {
  HandLayer l;
  const auto g = l.Gradients(NMGate::kHard, HardGateGradient::kZero);
  // δz = [1, 2] (both units active), δa = δz ⊙ g = [−1, 2].
  ExpectNear(g[0], {-1.0, -2.0, 2.0, 4.0});  // δa xᵀ
  ExpectNear(g[1], {-1.0, 2.0});
  for (int i = 2; i < 6; ++i) {
    ASSERT_TRUE(g[static_cast<size_t>(i)].defined());
    EXPECT_EQ(g[static_cast<size_t>(i)].abs().max().item<double>(), 0.0) << i;  // exactly
  }
}

TEST(NMLinear, StraightThroughAndSoftGradients) {
  // δg = δz ⊙ a = [−0.5, 1]; δu = δg ⊙ (1 − tanh²u) = [−0.5(1 − t1²), 1 − th²];
  // δh = W_mᵀ δu; δq = δh (q > 0).
  const double du0 = -0.5 * (1.0 - kTanh1 * kTanh1);       // −0.2099871
  const double du1 = 1.0 * (1.0 - kTanhHalf * kTanhHalf);  //  0.7864477
  const double dh = -0.5 * du0 + 0.25 * du1;               //  0.3016055
  for (NMGate gate : {NMGate::kHard, NMGate::kSoft}) {
    HandLayer l;
    const auto g = l.Gradients(gate, HardGateGradient::kStraightThrough);
    if (gate == NMGate::kHard) {
      ExpectNear(g[0], {-1.0, -2.0, 2.0, 4.0});  // δa = δz ⊙ sign(g), as with the zero gradient
    } else {
      // δa = δz ⊙ tanh(u) = [−t1, 2·th]
      ExpectNear(g[0], {-kTanh1, -2 * kTanh1, 2 * kTanhHalf, 4 * kTanhHalf});
    }
    ExpectNear(g[2], {dh, 2 * dh});  // δq xᵀ
    ExpectNear(g[3], {dh});
    ExpectNear(g[4], {du0 * 2.0, du1 * 2.0});  // δu h_mᵀ, h_m = 2
    ExpectNear(g[5], {du0, du1});
  }
}

TEST(NMLinear, ModuleInitialisationAndOptions) {
  const auto options = NMLinearOptions(7, 100, 4).gate(NMGate::kSoft);
  EXPECT_EQ(options.gate(), NMGate::kSoft);
  EXPECT_EQ(options.hard_gradient(), HardGateGradient::kZero);
  NMLinear a(options, Gen(3));
  NMLinear b(options, Gen(3));
  NMLinear c(options, Gen(4));
  ASSERT_EQ(a->parameters().size(), 6u);
  EXPECT_TRUE(torch::equal(a->std_layer->weight, b->std_layer->weight));
  EXPECT_FALSE(torch::equal(a->std_layer->weight, c->std_layer->weight));
  // Xavier-uniform bounds sqrt(6 / (fan_in + fan_out)); biases zero.
  const auto bound = [](double in, double out) { return std::sqrt(6.0 / (in + out)); };
  EXPECT_LE(a->std_layer->weight.abs().max().item<double>(), bound(7, 100));
  EXPECT_GT(a->std_layer->weight.abs().max().item<double>(), 0.9 * bound(7, 100));
  EXPECT_LE(a->in_nm->weight.abs().max().item<double>(), bound(7, 4));
  EXPECT_LE(a->out_nm->weight.abs().max().item<double>(), bound(4, 100));
  for (const auto* layer : {&a->std_layer, &a->in_nm, &a->out_nm}) {
    EXPECT_EQ((*layer)->bias.abs().max().item<double>(), 0.0);
  }
  // Names as the reference's state dict.
  const auto named = a->named_parameters();
  EXPECT_TRUE(named.contains("std.weight"));
  EXPECT_TRUE(named.contains("in_nm.bias"));
  EXPECT_TRUE(named.contains("out_nm.weight"));
  const auto act = a->ForwardActivities(torch::randn({5, 7}, Gen(1)));
  EXPECT_EQ(act.a.sizes(), (std::vector<int64_t>{5, 100}));
  EXPECT_EQ(act.h_m.sizes(), (std::vector<int64_t>{5, 4}));
  EXPECT_EQ(act.g.sizes(), (std::vector<int64_t>{5, 100}));
  EXPECT_TRUE(torch::equal(act.y, a->forward(torch::randn({5, 7}, Gen(1)))));
  EXPECT_THROW(NMLinear(NMLinearOptions(7, 0, 4), Gen(1)), RuntimeFailure);
}

TEST(NMGate, ParseAndNames) {
  EXPECT_EQ(ParseNMGate("soft"), NMGate::kSoft);
  EXPECT_EQ(ParseNMGate("hard"), NMGate::kHard);
  EXPECT_THROW(ParseNMGate("strict"), UsageError);
  EXPECT_EQ(ParseHardGateGradient("straight-through"), HardGateGradient::kStraightThrough);
  EXPECT_EQ(HardGateGradientName(HardGateGradient::kZero), "zero");
  EXPECT_EQ(HardGateValue(0.0f), 1.0f);
  EXPECT_EQ(HardGateValue(-0.0f), 1.0f);
  EXPECT_EQ(HardGateValue(-1e-30f), -1.0f);
  EXPECT_FALSE(GateIsDifferentiable(NMGate::kHard, HardGateGradient::kZero));
  EXPECT_TRUE(GateIsDifferentiable(NMGate::kHard, HardGateGradient::kStraightThrough));
}

}  // namespace nm_linear_test
}  // namespace
}  // namespace neuromod::nn
