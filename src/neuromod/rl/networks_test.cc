// The plain actor-critic's hand-differentiated path (ManualForward/ManualBackward over
// nn/fused_mlp.h) against its LibTorch autograd reference (Forward + the generic PPO loss):
// outputs, gradients (single- and multi-head) and one whole PPO update.
#include "neuromod/rl/networks.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/flat_rmsprop.h"
#include "neuromod/rl/ppo/ppo.h"
#include "testing/network_fixtures.h"
#include "testing/team_fixtures.h"

namespace neuromod::rl {
namespace {
namespace networks_test {

using neuromod::testing::MaxAbsDifference;
using neuromod::testing::PlainNet;
using neuromod::testing::PlainSamples;

constexpr int64_t kActions = neuromod::testing::kPlainActions;

class PlainManualGradients : public ::testing::TestWithParam<int> {};  // number of heads

TEST_P(PlainManualGradients, MatchAutograd) {
  const int heads = GetParam();
  auto net = PlainNet(/*manual=*/true, heads);
  const int head = heads - 1;  // the last head, so the selection matters
  net->SetTask(head, true);
  FlatRmsprop optimizer(net->TrainableParameters(), RmspropOptions());
  const PpoSamples batch = PlainSamples(*net, 5, /*seed=*/3);
  const int64_t rows = batch.size();
  PpoOptions options;

  optimizer.ZeroGrad();
  const PpoLoss loss = ComputePpoLoss(*net, batch, options);
  loss.total.backward();
  const torch::Tensor expected = optimizer.flat_grad().clone();
  ASSERT_GT(expected.norm().item<double>(), 1e-3);

  optimizer.ZeroGrad();
  std::vector<float> logits(rows * kActions), values(rows), dlogits(rows * kActions), dvalues(rows);
  net->ManualForward(batch.states.data_ptr<float>(), rows, logits.data(), values.data());
  {
    torch::NoGradGuard no_grad;
    const ActorCriticOutput out = net->Forward(batch.states);
    const torch::Tensor manual_logits = torch::from_blob(logits.data(), {rows, kActions});
    const torch::Tensor manual_values = torch::from_blob(values.data(), {rows});
    EXPECT_TRUE(torch::allclose(manual_logits, out.logits, 0.0, 1e-5))
        << "max |Δ| = " << MaxAbsDifference(manual_logits, out.logits);
    EXPECT_TRUE(torch::allclose(manual_values, out.value, 0.0, 1e-5))
        << "max |Δ| = " << MaxAbsDifference(manual_values, out.value);
  }
  const PpoLossValues f = PpoLossAndGradient(
      logits.data(), values.data(), batch.actions.data_ptr<int64_t>(),
      batch.old_log_probs.data_ptr<float>(), batch.returns.data_ptr<float>(),
      batch.advantages.data_ptr<float>(), rows, kActions, options, dlogits.data(), dvalues.data());
  EXPECT_NEAR(f.total, loss.total.item<double>(), 1e-5);
  net->ManualBackward(dlogits.data(), dvalues.data());
  const torch::Tensor manual = optimizer.flat_grad().clone();
  EXPECT_TRUE(torch::allclose(manual, expected, 1e-4, 1e-6))
      << "max |Δ| = " << MaxAbsDifference(manual, expected);

  // The backward adds to the gradient buffers (FlatRmsprop zeroes them between minibatches).
  net->ManualBackward(dlogits.data(), dvalues.data());
  EXPECT_TRUE(torch::allclose(optimizer.flat_grad(), 2 * expected, 1e-4, 1e-6));

  // Heads of other tasks receive nothing; the selected head does (bias included).
  std::ostringstream marker;  // "_<head>." in the multi-head parameter names
  marker << '_' << head << '.';
  for (const auto& item : net->named_parameters()) {
    const std::string& name = item.key();
    const torch::Tensor& p = item.value();
    const bool selected_head = name.find(marker.str()) != std::string::npos;
    const bool other_head = heads > 1 && !selected_head && name.find("trunk") == std::string::npos;
    const double g = p.grad().abs().sum().item<double>();
    if (other_head) {
      EXPECT_EQ(g, 0.0) << name;
    } else {
      EXPECT_GT(g, 0.0) << name;
    }
  }
}

// Teams of 2 and 3 threads give the same outputs, gradients and parameters as the calling thread
// alone (uneven parts: widths 40 and 37, 21 inputs).
TEST_P(PlainManualGradients, TeamGivesTheSameBits) {
  auto make = [&] {
    auto gen = at::make_generator<at::CPUGeneratorImpl>(11);
    return std::make_shared<CategoricalActorCriticNetImpl>(
        ActorCriticNetOptions(21, 3).hidden_sizes({40, 37}).num_heads(GetParam()), gen);
  };
  const auto expected = testing::TeamStepBits(*make(), 21, nullptr);
  for (int size : {2, 3}) {
    SpinTeam team(size);
    EXPECT_EQ(testing::TeamStepBits(*make(), 21, &team), expected) << size << " threads";
  }
}

INSTANTIATE_TEST_SUITE_P(Heads, PlainManualGradients, ::testing::Values(1, 3));

TEST(PlainManualGradients, OnePpoUpdateMatchesAutograd) {
  PpoOptions options;
  options.num_mini_batches = 8;  // 64 samples → 8 minibatches of 8
  // RMSprop's first steps are ≈ ±lr·10 whatever |g| is (g / √(0.01 g²)); a larger eps keeps the
  // step proportional to g for gradients at rounding level, so that both paths' rounding noise
  // stays small in the parameters.
  options.rmsprop_eps = 1e-2;
  options.learning_rate = 1e-2;
  auto fast = PlainNet(/*manual=*/true, 2);
  auto reference = PlainNet(/*manual=*/false, 2);
  fast->SetTask(1, true);
  reference->SetTask(1, true);
  const env::Space space = env::Space::Box({4}, env::DType::kUInt8, 0, 255);
  auto gen_fast = at::make_generator<at::CPUGeneratorImpl>(21);
  auto gen_reference = at::make_generator<at::CPUGeneratorImpl>(21);
  Ppo ppo_fast(options, fast, fast->TrainableParameters(), gen_fast, ObservationEncoder(space, 2));
  Ppo ppo_reference(options, reference, reference->TrainableParameters(), gen_reference,
                    ObservationEncoder(space, 2));
  const PpoSamples samples = PlainSamples(*reference, 64, /*seed=*/4);
  const torch::Tensor before = ppo_fast.optimizer().flat_params().clone();
  ASSERT_TRUE(torch::equal(before, ppo_reference.optimizer().flat_params()));

  PpoIterationStats stats_fast, stats_reference;
  ppo_fast.Update(samples, {}, stats_fast);
  ppo_reference.Update(samples, {}, stats_reference);
  const torch::Tensor& a = ppo_fast.optimizer().flat_params();
  const torch::Tensor& b = ppo_reference.optimizer().flat_params();
  EXPECT_GT(MaxAbsDifference(a, before), 1e-3);  // the update moved the parameters
  EXPECT_TRUE(torch::allclose(a, b, 1e-4, 1e-6)) << "max |Δ| = " << MaxAbsDifference(a, b);
  EXPECT_TRUE(torch::allclose(ppo_fast.optimizer().square_avg(),
                              ppo_reference.optimizer().square_avg(), 1e-3, 1e-9));
  EXPECT_NEAR(stats_fast.policy_loss, stats_reference.policy_loss, 1e-5);
  EXPECT_NEAR(stats_fast.value_loss, stats_reference.value_loss, 1e-5);
  EXPECT_NEAR(stats_fast.entropy, stats_reference.entropy, 1e-5);
  EXPECT_NEAR(stats_fast.grad_norm, stats_reference.grad_norm, 1e-4 * stats_reference.grad_norm);
}

}  // namespace networks_test
}  // namespace
}  // namespace neuromod::rl
