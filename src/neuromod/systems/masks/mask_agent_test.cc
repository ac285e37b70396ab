#include "neuromod/systems/masks/mask_agent.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "neuromod/nn/libtorch.h"
#include "testing/agent_fixtures.h"

namespace neuromod::systems::masks {
namespace {
namespace mask_agent_test {

using neuromod::testing::Make;
using neuromod::testing::Params;
using neuromod::testing::Same;
using neuromod::testing::Train;

TEST(MaskAgent, BackboneFrozenAndOldMasksUntouched) {
  auto agent = Make("mask-blc");
  auto& mask = dynamic_cast<MaskAgent&>(*agent);
  agent->BeginTask({0, 0});
  Train(*agent, 0, 2, 1);
  agent->EndTask();
  const auto& layers = mask.mask_network().layers();
  std::vector<torch::Tensor> w, s0, s1;
  for (const auto& [name, l] : layers) {
    w.push_back(l->weight().clone());
    s0.push_back(l->scores()[0].clone());
    s1.push_back(l->scores()[1].clone());
  }
  agent->BeginTask({1, 1});
  EXPECT_NEAR(layers[0].second->Coefficients(1)[0], 0.5, 1e-7);
  Train(*agent, 1, 2, 0);
  for (size_t i = 0; i < layers.size(); ++i) {
    const auto& l = layers[i].second;
    EXPECT_TRUE(torch::equal(l->weight(), w[i])) << layers[i].first;
    EXPECT_TRUE(torch::equal(l->scores()[0], s0[i])) << layers[i].first;
    EXPECT_FALSE(torch::equal(l->scores()[1], s1[i])) << layers[i].first;
    EXPECT_NE(l->Coefficients(1)[0], 0.5);  // β trained
  }
  agent->EndTask();
  const Json a = agent->Analysis();
  ASSERT_EQ(a["layers"].size(), 5u);
  EXPECT_EQ(a["layers"][0]["coefficients"].size(), 2u);
  EXPECT_EQ(a["layers"][0]["hamming"][0][0], 0);
  EXPECT_GT(a["layers"][0]["hamming"][0][1].get<int64_t>(), 0);
  // Bit-packed per layer: 6·200/8 + 2·200·200/8 + 200·3/8 + 200/8.
  EXPECT_EQ(a["mask_bytes_per_task"].get<int64_t>(), 150 + 5000 + 5000 + 75 + 25);
  const double ones = a["layers"][0]["fraction_ones"][0];
  EXPECT_GT(ones, 0.4);
  EXPECT_LT(ones, 0.6);
}

TEST(MaskAgent, InferenceCacheSeesOptimiserSteps) {
  nn::MaskedLinear layer(nn::MaskedLinearOptions(3, 2),
                         at::make_generator<at::CPUGeneratorImpl>(2));
  rl::FlatRmsprop opt(layer->CurrentTrainableParameters(), rl::RmspropOptions().lr(1.0));
  const auto x = torch::ones({1, 3});
  torch::Tensor before;
  {
    torch::NoGradGuard ng;
    before = layer->forward(x).clone();
  }
  layer->forward(x).sum().backward();
  opt.Step();  // lr 1 moves every score by ~1: signs flip
  torch::NoGradGuard ng;
  const auto after = layer->forward(x);
  EXPECT_TRUE(torch::allclose(after, torch::mm(x, (layer->weight() * layer->Mask(0)).t())));
  EXPECT_FALSE(torch::equal(before, after));
}

TEST(MaskAgent, UnseenTaskUsesTaskZeroMask) {
  auto agent = Make("mask-ri");
  agent->BeginTask({0, 0});
  Train(*agent, 0, 1, 1);
  agent->EndTask();
  std::vector<std::byte> obs(4, std::byte{80});
  agent->SelectTask({1, 1});
  const auto p_unseen = agent->ActionProbabilities(obs);
  auto& net = dynamic_cast<MaskAgent&>(*agent).mask_network();
  EXPECT_EQ(net.task(), 0);
  (void)p_unseen;
}

}  // namespace mask_agent_test
}  // namespace
}  // namespace neuromod::systems::masks
