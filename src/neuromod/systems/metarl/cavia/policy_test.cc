#include "neuromod/systems/metarl/cavia/policy.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/systems/metarl/engine/mlp_layout.h"

namespace neuromod::metarl {
namespace {
namespace policy_test {

at::Generator Gen(uint64_t seed) { return at::make_generator<at::CPUGeneratorImpl>(seed); }

// CT-graph d4 (Table 4.1 / train_ctgraphd4_nm.sh): obs 65, context 20, hidden 600 × 2, NM 32,
// 3 actions.
MlpSpec CtD4() {
  MlpSpec s;
  s.obs_dim = 65;
  s.context_dim = 20;
  s.hidden = {600, 600};
  s.nm_size = 32;
  s.head = HeadKind::kCategorical;
  s.action_dim = 3;
  return s;
}

// 2D navigation: obs 2, context 5, hidden 100 × 2, NM 4, Gaussian over 2 dimensions.
MlpSpec Nav() {
  MlpSpec s;
  s.obs_dim = 2;
  s.context_dim = 5;
  s.hidden = {100, 100};
  s.nm_size = 4;
  s.head = HeadKind::kGaussian;
  s.action_dim = 2;
  return s;
}

TEST(MlpLayout, ParameterCountsOfTheReferenceNetworks) {
  // NPN d4: layer 1 std 85·600+600, in_nm 85·32+32, out_nm 32·600+600; layer 2 std 600·600+600,
  // in_nm 600·32+32, out_nm 32·600+600; output 600·3+3:
  // 51,600 + 2,752 + 19,800 + 360,600 + 19,232 + 19,800 + 1,803 = 475,587.
  EXPECT_EQ(ParameterCount(CtD4()), 475587);
  // SPN d4: 51,600 + 360,600 + 1,803 = 414,003.
  EXPECT_EQ(ParameterCount(ResolvePolicy(PolicyKind::kSpn, CtD4())), 414003);
  // The reference's larger baseline: hidden 647 → 86·647 + 648·647 + 648·3 = 476,842 ≥ 475,587
  // (646 gives 475,459 <).
  const MlpSpec wide = ResolvePolicy(PolicyKind::kSpnWide, CtD4());
  EXPECT_EQ(wide.hidden, (std::vector<int64_t>{647, 647}));
  EXPECT_EQ(ParameterCount(wide), 476842);
  // spn-deep: 3 layers of h with 2h² + 91h + 3 ≥ 475,587 → h = 466 (2·466² + 91·466 + 3 =
  // 476,721; 465 gives 474,768).
  const MlpSpec deep = ResolvePolicy(PolicyKind::kSpnDeep, CtD4());
  EXPECT_EQ(deep.hidden, (std::vector<int64_t>{466, 466, 466}));
  EXPECT_EQ(ParameterCount(deep), 476721);
  EXPECT_EQ(deep.nm_size, 0);
  // Nav NPN: (7·100+100) + (7·4+4) + (4·100+100) + (100·100+100) + (100·4+4) + (4·100+100)
  // + (100·2+2) + 2 = 800 + 32 + 500 + 10,100 + 404 + 500 + 202 + 2 = 12,540; SPN 11,104.
  EXPECT_EQ(ParameterCount(Nav()), 12540);
  EXPECT_EQ(ParameterCount(ResolvePolicy(PolicyKind::kSpn, Nav())), 11104);
  EXPECT_EQ(ResolvePolicy(PolicyKind::kSpnWide, Nav()).hidden, (std::vector<int64_t>{107, 107}));
}

TEST(MlpLayout, NamesOffsetsAndBadInput) {
  const MlpLayout layout(Nav());
  const auto& slots = layout.slots();
  EXPECT_EQ(slots.front().name, "layer1.std.weight");
  EXPECT_EQ(slots.front().shape, (std::vector<int64_t>{100, 7}));
  EXPECT_EQ(slots[2].name, "layer1.in_nm.weight");
  EXPECT_EQ(slots.back().name, "sigma");
  EXPECT_EQ(layout.log_std(), layout.size() - 2);
  EXPECT_EQ(MlpLayout(ResolvePolicy(PolicyKind::kSpn, CtD4())).slots().back().name, "layer3.bias");
  EXPECT_EQ(ParsePolicyKind("spn-deep"), PolicyKind::kSpnDeep);
  EXPECT_THROW(ParsePolicyKind("lstm"), UsageError);
  MlpSpec bad = Nav();
  bad.hidden = {100, -5};
  EXPECT_THROW(MlpLayout{bad}, UsageError);
  bad = Nav();
  bad.nm_size = 0;
  EXPECT_THROW(ResolvePolicy(PolicyKind::kSpnWide, bad), UsageError);
}

TEST(MetaPolicy, InitialisationFlatParametersAndForwardPaths) {
  MetaPolicy a(Nav(), Gen(7)), b(Nav(), Gen(7));
  EXPECT_EQ(a->num_parameters(), 12540);
  const auto theta = a->FlatParameters();
  EXPECT_TRUE(torch::equal(theta, b->FlatParameters()));
  const MlpLayout& layout = a->layout();
  // Biases zero, log-std 0, weights within the Xavier bound of their layer.
  for (const ParameterSlot& slot : layout.slots()) {
    const auto t = theta.narrow(0, slot.offset, slot.numel());
    if (slot.shape.size() == 1) {
      EXPECT_EQ(t.abs().max().item<double>(), 0.0) << slot.name;
    } else {
      const double bound = std::sqrt(6.0 / static_cast<double>(slot.shape[0] + slot.shape[1]));
      EXPECT_LE(t.abs().max().item<double>(), bound) << slot.name;
    }
  }
  // The module's own parameters and explicit flat parameters give the same distribution.
  const auto obs = torch::randn({4, 2}, Gen(1));
  const auto ctx = torch::randn({5}, Gen(2));
  const auto d1 = a->Forward(obs, ctx);
  const auto d2 = a->Forward(obs, ctx, theta);
  EXPECT_TRUE(torch::allclose(d1.mean, d2.mean));
  // Per-row contexts equal to the shared one give the same result; the context matters.
  const auto d3 = a->Forward(obs, ctx.unsqueeze(0).expand({4, 5}), theta);
  EXPECT_TRUE(torch::allclose(d1.mean, d3.mean));
  EXPECT_FALSE(torch::allclose(d1.mean, a->Forward(obs, torch::zeros({5})).mean));
  // Round trip through raw floats.
  std::vector<float> raw(static_cast<size_t>(a->num_parameters()));
  b->SetFlatParameters(theta * 2.0);
  b->CopyParametersTo(raw.data());
  EXPECT_FLOAT_EQ(raw[5], 2.0f * theta[5].item<float>());
  // The log-std is clamped at log 1e-6.
  b->SetFlatParameters(torch::full({b->num_parameters()}, -20.0));
  EXPECT_NEAR(b->Forward(obs, ctx).log_std[0].item<double>(), std::log(1e-6), 1e-6);
  // Activities: NM layers expose a, h_m, g, y.
  const auto fwd = a->ForwardWithActivities(obs, ctx, torch::Tensor());
  ASSERT_EQ(fwd.layers.size(), 2u);
  EXPECT_EQ(fwd.layers[0].h_m.sizes(), (std::vector<int64_t>{4, 4}));
  EXPECT_EQ(fwd.layers[1].g.sizes(), (std::vector<int64_t>{4, 100}));
}

}  // namespace policy_test
}  // namespace
}  // namespace neuromod::metarl
