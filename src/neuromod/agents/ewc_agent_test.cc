#include "neuromod/agents/ewc_agent.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "neuromod/nn/libtorch.h"
#include "testing/agent_fixtures.h"
#include "testing/network_fixtures.h"

namespace neuromod::agents {
namespace {
namespace ewc_agent_test {

using neuromod::testing::Make;
using neuromod::testing::Params;
using neuromod::testing::Same;
using neuromod::testing::Train;

// Free logits and value parameters (input ignored): the Fisher of the value loss is
// hand-computable.
class FreeNet : public rl::ActorCriticImpl {
 public:
  FreeNet() {
    logits = register_parameter("logits", torch::zeros({2}));
    value = register_parameter("value", torch::tensor({0.5f}));
  }
  rl::ActorCriticOutput Forward(const torch::Tensor& x) override {
    return {logits.unsqueeze(0).expand({x.size(0), 2}), value.expand({x.size(0)})};
  }
  torch::Tensor logits, value;
};

TEST(Ewc, FisherPenaltyAndOnlineUpdate) {
  FreeNet net;
  rl::FlatRmsprop opt(net.parameters(), rl::RmspropOptions());
  rl::PpoOptions o;
  o.num_mini_batches = 2;  // 16 samples → minibatches of 8
  // Equal advantages normalise to 0, so only the value loss 0.5·mean((R − V)²) has a gradient:
  // dV = V − R = 0.5 − 2 = −1.5 in every minibatch → F_value = Σ_mb 1.5² / 8.
  rl::PpoSamples s{torch::zeros({16, 1}), torch::zeros({16}, torch::kLong),
                   torch::full({16}, std::log(0.5f)), torch::full({16}, 2.0f),
                   torch::full({16}, 3.0f)};
  auto gen = at::make_generator<at::CPUGeneratorImpl>(1);
  const auto f = EwcFisher(net, opt, {s, s, s}, o, gen);
  ASSERT_EQ(f.numel(), 3);
  EXPECT_NEAR(f[0].item<double>(), 0.0, 1e-12);
  EXPECT_NEAR(f[1].item<double>(), 0.0, 1e-12);
  EXPECT_NEAR(f[2].item<double>(), 3 * 2 * 2.25 / 8.0, 1e-6);
  const auto online = OnlineFisher(torch::tensor({1.0f, 2.0f}), torch::tensor({3.0f, 0.0f}), 0.5);
  EXPECT_TRUE(torch::allclose(online, torch::tensor({2.0f, 1.0f})));
  const auto first = OnlineFisher(torch::Tensor(), torch::tensor({3.0f, 1.0f}), 0.5);
  EXPECT_TRUE(torch::allclose(first, torch::tensor({1.5f, 0.5f})));
  // Penalty λ Σ F (θ − θ*)² = 100·(2·0.25 + 1·4) = 450; gradient 2λF(θ − θ*) = (−200, 400).
  torch::Tensor grad = torch::tensor({1.0f, 1.0f});
  const double pen = EwcPenalty(torch::tensor({0.5f, 3.0f}), torch::tensor({1.0f, 1.0f}),
                                torch::tensor({2.0f, 1.0f}), 100.0, grad);
  EXPECT_NEAR(pen, 450.0, 1e-4);
  EXPECT_TRUE(torch::allclose(grad, torch::tensor({-199.0f, 401.0f})));
}

TEST(Ewc, AgentAccumulatesFisherAtTaskEnd) {
  auto agent = Make("ewc-sh");
  auto& ewc = dynamic_cast<EwcAgent&>(*agent);
  agent->BeginTask({0, 0});
  Train(*agent, 0, 2, 1);
  EXPECT_EQ(ewc.stored_rollouts(), 2u);
  agent->EndTask();
  EXPECT_EQ(ewc.stored_rollouts(), 0u);
  ASSERT_TRUE(ewc.fisher().defined());
  EXPECT_GT(ewc.fisher().sum().item<double>(), 0.0);
  EXPECT_TRUE(torch::equal(ewc.anchor(), ewc.ppo().optimizer().flat_params()));
  agent->BeginTask({1, 1});
  auto envs = neuromod::testing::MakeBandits(2);
  const auto stats = agent->TrainIteration(*envs);
  EXPECT_GT(stats.values.at(3), 0.0);  // penalty (PpoIterationStats::Names order)
}

// The Fisher and the penalised update on the hand-differentiated path equal the autograd
// reference's (multi-head network, second head selected).
TEST(Ewc, FastPathFisherAndPenalisedUpdateMatchAutograd) {
  using neuromod::testing::MaxAbsDifference;
  rl::PpoOptions options;
  options.num_mini_batches = 8;  // 64 samples → minibatches of 8
  options.rmsprop_eps = 1e-2;    // see rl/networks_test.cc: keeps rounding noise proportional
  options.learning_rate = 1e-2;
  const env::Space space = env::Space::Box({4}, env::DType::kUInt8, 0, 255);
  struct Path {
    explicit Path(bool manual)
        : net(neuromod::testing::PlainNet(manual, 2)),
          gen(at::make_generator<at::CPUGeneratorImpl>(31)) {}
    std::shared_ptr<rl::CategoricalActorCriticNetImpl> net;
    at::Generator gen;
    std::unique_ptr<rl::Ppo> ppo;
  };
  Path fast(true), reference(false);
  for (Path* p : {&fast, &reference}) {
    p->net->SetTask(1, true);
    p->ppo = std::make_unique<rl::Ppo>(options, p->net, p->net->TrainableParameters(), p->gen,
                                       rl::ObservationEncoder(space, 2));
  }
  const std::vector<rl::PpoSamples> rollouts = {
      neuromod::testing::PlainSamples(*reference.net, 64, 4),
      neuromod::testing::PlainSamples(*reference.net, 64, 5)};
  const torch::Tensor f_fast =
      EwcFisher(*fast.net, fast.ppo->optimizer(), rollouts, options, fast.gen);
  const torch::Tensor f_reference =
      EwcFisher(*reference.net, reference.ppo->optimizer(), rollouts, options, reference.gen);
  ASSERT_GT(f_reference.sum().item<double>(), 1e-3);
  EXPECT_TRUE(torch::allclose(f_fast, f_reference, 1e-4, 1e-9))
      << "max |Δ| = " << MaxAbsDifference(f_fast, f_reference);
  EXPECT_EQ(fast.ppo->optimizer().flat_grad().abs().sum().item<double>(), 0.0);  // left zeroed

  // θ* a little away from θ, so the penalty and its gradient matter in the update.
  auto noise = at::make_generator<at::CPUGeneratorImpl>(8);
  const torch::Tensor params = reference.ppo->optimizer().flat_params().clone();
  const torch::Tensor anchor = params + 0.05 * torch::randn(params.sizes(), noise);
  const torch::Tensor fisher = OnlineFisher(torch::Tensor(), f_reference, 0.5);
  const rl::Ppo::Penalty penalty = [&](const torch::Tensor& theta, torch::Tensor& grad) {
    return EwcPenalty(theta, anchor, fisher, 100.0, grad);
  };
  rl::PpoIterationStats stats_fast, stats_reference;
  fast.ppo->Update(rollouts[0], penalty, stats_fast);
  reference.ppo->Update(rollouts[0], penalty, stats_reference);
  const torch::Tensor& a = fast.ppo->optimizer().flat_params();
  const torch::Tensor& b = reference.ppo->optimizer().flat_params();
  EXPECT_GT(MaxAbsDifference(a, params), 1e-3);
  EXPECT_TRUE(torch::allclose(a, b, 1e-4, 1e-6)) << "max |Δ| = " << MaxAbsDifference(a, b);
  EXPECT_GT(stats_reference.penalty, 0.0);
  EXPECT_NEAR(stats_fast.penalty, stats_reference.penalty, 1e-4 * stats_reference.penalty);
  EXPECT_NEAR(stats_fast.policy_loss, stats_reference.policy_loss, 1e-5);
}

}  // namespace ewc_agent_test
}  // namespace
}  // namespace neuromod::agents
