#include "neuromod/systems/masks/mask_network.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <vector>

#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/flat_rmsprop.h"
#include "neuromod/rl/ppo/ppo.h"
#include "testing/team_fixtures.h"

namespace neuromod::systems::masks {
namespace {
namespace mask_network_test {

constexpr int64_t kInput = 6, kActions = 3, kBatch = 5;

struct Case {
  nn::MaskCombination combination;
  nn::MaskType type;
  bool strict;
  int task;  // the task whose gradients are compared (t > 0 combines for LC/BLC)
};

// A network that has learned tasks 0 .. task−1 (with scores and β moved away from their
// initial values, so that every coefficient and mask differs) and starts `task`.
MaskActorCriticNet Prepared(const Case& c, int64_t input = kInput,
                            std::vector<int64_t> hidden = {5, 4}) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(11);
  MaskActorCriticNet net(MaskNetOptions(input, kActions)
                             .hidden_sizes(hidden)
                             .mask(nn::MaskedLayerOptions()
                                       .num_tasks(3)
                                       .combination(c.combination)
                                       .mask_type(c.type)
                                       .strict_threshold(c.strict)),
                         gen);
  torch::NoGradGuard no_grad;
  auto noise = at::make_generator<at::CPUGeneratorImpl>(5);
  for (int t = 0; t <= c.task; ++t) {
    net->SetTask(t, /*new_task=*/true);
    for (auto& [name, layer] : net->layers()) {
      layer->scores()[static_cast<size_t>(t)].add_(
          torch::empty_like(layer->scores()[static_cast<size_t>(t)]).normal_(0.0, 0.3, noise));
      if (layer->beta().defined()) {
        layer->beta()[t].add_(torch::empty({3}).normal_(0.0, 0.5, noise));
      }
    }
    if (t < c.task) net->EndTask();
  }
  return net;
}

rl::PpoSamples Batch() {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(3);
  rl::PpoSamples b;
  b.states = torch::rand({kBatch, kInput}, gen);
  b.actions = torch::tensor({0, 2, 1, 1, 0}, torch::kLong);
  b.old_log_probs = torch::log(torch::tensor({0.2f, 0.5f, 0.3f, 0.4f, 0.35f}));
  b.returns = torch::randn({kBatch}, gen);
  b.advantages = torch::randn({kBatch}, gen);
  return b;
}

class ManualGradients : public ::testing::TestWithParam<Case> {};

TEST_P(ManualGradients, MatchAutograd) {
  const Case c = GetParam();
  MaskActorCriticNet net = Prepared(c);
  rl::FlatRmsprop optimizer(net->TrainableParameters(), rl::RmspropOptions().lr(0.01));
  const rl::PpoSamples batch = Batch();
  rl::PpoOptions options;

  // Autograd over the generic loss graph.
  optimizer.ZeroGrad();
  const rl::PpoLoss loss = rl::ComputePpoLoss(*net, batch, options);
  loss.total.backward();
  const torch::Tensor expected = optimizer.flat_grad().clone();
  ASSERT_GT(expected.norm().item<double>(), 1e-4);

  // Hand-written forward and backward.
  optimizer.ZeroGrad();
  std::vector<float> logits(kBatch * kActions), values(kBatch), dlogits(kBatch * kActions),
      dvalues(kBatch);
  net->ManualForward(batch.states.data_ptr<float>(), kBatch, logits.data(), values.data());
  torch::Tensor reference_logits, reference_values;
  {
    torch::NoGradGuard no_grad;
    const rl::ActorCriticOutput out = net->Forward(batch.states);
    reference_logits = out.logits.contiguous();
    reference_values = out.value.contiguous();
  }
  for (int64_t i = 0; i < kBatch * kActions; ++i) {
    EXPECT_NEAR(logits[static_cast<size_t>(i)], reference_logits.data_ptr<float>()[i], 1e-5);
  }
  for (int64_t i = 0; i < kBatch; ++i) {
    EXPECT_NEAR(values[static_cast<size_t>(i)], reference_values.data_ptr<float>()[i], 1e-5);
  }
  const rl::PpoLossValues f =
      rl::PpoLossAndGradient(logits.data(), values.data(), batch.actions.data_ptr<int64_t>(),
                             batch.old_log_probs.data_ptr<float>(), batch.returns.data_ptr<float>(),
                             batch.advantages.data_ptr<float>(), kBatch, kActions, options,
                             dlogits.data(), dvalues.data());
  EXPECT_NEAR(f.total, loss.total.item<double>(), 1e-5);
  net->ManualBackward(dlogits.data(), dvalues.data());
  const torch::Tensor manual = optimizer.flat_grad();
  EXPECT_TRUE(torch::allclose(manual, expected, 1e-4, 1e-6))
      << "max |Δ| = " << (manual - expected).abs().max().item<double>();

  if (c.combination != nn::MaskCombination::kRandom && c.task > 0) {
    // β[t, 0..t] receives gradient, the other rows none.
    const auto& layer = net->layers().front().second;
    const torch::Tensor g = layer->beta().grad();
    EXPECT_GT(g[c.task].abs().sum().item<double>(), 0.0);
    for (int t = 0; t < 3; ++t) {
      if (t != c.task) {
        EXPECT_EQ(g[t].abs().sum().item<double>(), 0.0) << t;
      }
    }
  }

  // The cached effective weights follow in-place changes of the scores and β.
  {
    torch::NoGradGuard no_grad;
    for (auto& [name, layer] : net->layers()) {
      layer->scores()[static_cast<size_t>(c.task)].neg_();
      if (layer->beta().defined()) layer->beta()[c.task][0].add_(1.0);
    }
  }
  net->ManualForward(batch.states.data_ptr<float>(), kBatch, logits.data(), values.data());
  torch::NoGradGuard no_grad;
  const torch::Tensor after = net->Forward(batch.states).logits.contiguous();
  EXPECT_FALSE(torch::equal(after, reference_logits));
  for (int64_t i = 0; i < kBatch * kActions; ++i) {
    EXPECT_NEAR(logits[static_cast<size_t>(i)], after.data_ptr<float>()[i], 1e-5);
  }
}

// Teams of 2 and 3 threads give the same outputs, gradients (scores and β) and parameters as the
// calling thread alone. Widths 37 and 40 with 21 inputs: uneven parts and in % 8 tails.
TEST_P(ManualGradients, TeamGivesTheSameBits) {
  const std::vector<int64_t> hidden{40, 37};
  auto alone = Prepared(GetParam(), 21, hidden);
  const auto expected = testing::TeamStepBits(*alone, 21, nullptr);
  for (int size : {2, 3}) {
    SpinTeam team(size);
    auto net = Prepared(GetParam(), 21, hidden);
    EXPECT_EQ(testing::TeamStepBits(*net, 21, &team), expected) << size << " threads";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Masks, ManualGradients,
    ::testing::Values(Case{nn::MaskCombination::kRandom, nn::MaskType::kBinary, false, 1},
                      Case{nn::MaskCombination::kLinear, nn::MaskType::kBinary, false, 0},
                      Case{nn::MaskCombination::kLinear, nn::MaskType::kBinary, false, 2},
                      Case{nn::MaskCombination::kBalancedLinear, nn::MaskType::kBinary, true, 2},
                      Case{nn::MaskCombination::kLinear, nn::MaskType::kContinuous, false, 1},
                      Case{nn::MaskCombination::kBalancedLinear, nn::MaskType::kContinuous, false,
                           2}));

}  // namespace mask_network_test
}  // namespace
}  // namespace neuromod::systems::masks
