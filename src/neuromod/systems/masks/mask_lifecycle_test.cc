// Mask LC/BLC across task boundaries against the reference's optimiser (mask-lrl 584f785 /
// maskblc d08656e, `PPOContinualLearnerAgent`): there one torch RMSprop holds every parameter of
// the network and `clip_grad_norm_` runs over all of them. An old task's scores are detached in
// the combination, so their `.grad` is a zero tensor (PyTorch 1.x `zero_grad`) or None (2.x);
// a future task's scores never enter the graph (`.grad` None, skipped). Ours rebinds a flat
// RMSprop to the current task's scores and β at each new task (`Ppo::SetTrainable`, keeping β's
// running averages) and differentiates by hand. The two must give the same scores and β.
#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>
#include <torch/nn/utils/clip_grad.h>

#include <memory>
#include <vector>

#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/ppo/ppo.h"
#include "neuromod/systems/masks/mask_network.h"

namespace neuromod::systems::masks {
namespace {
namespace mask_lifecycle_test {

constexpr int64_t kInput = 6, kActions = 3, kSamples = 64, kTasks = 3;

MaskNetOptions NetOptions(nn::MaskCombination combination) {
  return MaskNetOptions(kInput, kActions)
      .hidden_sizes({5, 4})
      .mask(nn::MaskedLayerOptions().num_tasks(kTasks).combination(combination));
}

rl::PpoOptions Options() {
  rl::PpoOptions o;
  o.learning_rate = 1e-3;
  o.num_mini_batches = 8;  // minibatches of 8, as the reference's 512 / 64
  o.gradient_clip = 0.01;  // small enough that clipping over the whole parameter set matters
  return o;
}

rl::PpoSamples Samples(int task, int round) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(100 + 10 * task + round);
  rl::PpoSamples s;
  s.states = torch::rand({kSamples, kInput}, gen);
  s.actions = torch::randint(0, kActions, {kSamples}, gen, torch::kLong);
  s.old_log_probs = torch::full({kSamples}, std::log(1.0 / kActions));
  s.returns = torch::randn({kSamples}, gen);
  s.advantages = torch::randn({kSamples}, gen);
  return s;
}

enum class ZeroGrad { kZeroTensor, kNone };

// The reference's iteration on one rollout: normalised advantages, the minibatches of one
// shuffle, autograd through the masked network, clip over all parameters, one RMSprop over all.
void ReferenceUpdate(MaskActorCriticNetImpl& net, torch::optim::RMSprop& optimizer,
                     const rl::PpoSamples& samples, const rl::PpoOptions& options,
                     at::Generator& generator, ZeroGrad zero) {
  rl::PpoSamples data = samples;
  data.advantages = rl::NormalizeAdvantages(samples.advantages);
  const rl::MinibatchPlan plan = rl::PlanMinibatches(data.size(), options, generator);
  const rl::PpoSamples shuffled = data.IndexSelect(plan.permutations.at(0));
  for (int64_t begin = 0; begin < plan.num_samples; begin += plan.batch_size) {
    if (zero == ZeroGrad::kZeroTensor) {
      optimizer.zero_grad();  // LibTorch 1.13: defined grads are zeroed, as PyTorch 1.x
    } else {
      for (auto& p : net.parameters()) p.mutable_grad() = torch::Tensor();
    }
    rl::ComputePpoLoss(net, shuffled.Slice(begin, plan.batch_size), options).total.backward();
    torch::nn::utils::clip_grad_norm_(net.parameters(), options.gradient_clip);
    optimizer.step();
  }
}

struct Case {
  nn::MaskCombination combination;
  ZeroGrad zero;
};

class MaskLifecycle : public ::testing::TestWithParam<Case> {};

TEST_P(MaskLifecycle, TrainingAcrossTasksMatchesOneRmspropOverEveryParameter) {
  const Case c = GetParam();
  const rl::PpoOptions options = Options();
  auto ours = std::make_shared<MaskActorCriticNetImpl>(
      NetOptions(c.combination), at::make_generator<at::CPUGeneratorImpl>(11));
  auto reference = std::make_shared<MaskActorCriticNetImpl>(
      NetOptions(c.combination), at::make_generator<at::CPUGeneratorImpl>(11));
  at::Generator shuffle = at::make_generator<at::CPUGeneratorImpl>(5);
  rl::Ppo ppo(options, ours, ours->TrainableParameters(), shuffle,
              rl::ObservationEncoder(env::Space::Box({kInput}, env::DType::kFloat32, 0, 1), 0));
  at::Generator reference_shuffle = at::make_generator<at::CPUGeneratorImpl>(5);
  torch::optim::RMSprop rmsprop(
      reference->parameters(),
      torch::optim::RMSpropOptions(options.learning_rate).alpha(0.99).eps(1e-8));

  const auto& layers = ours->layers();
  const auto& reference_layers = reference->layers();
  std::vector<torch::Tensor> initial_scores;
  for (const auto& [name, layer] : layers) {
    for (const auto& s : layer->scores()) initial_scores.push_back(s.detach().clone());
  }
  for (int t = 0; t < kTasks; ++t) {
    ours->SetTask(t, /*new_task=*/true);
    ppo.SetTrainable(ours->TrainableParameters());  // what MaskAgent::BeginTask does
    reference->SetTask(t, /*new_task=*/true);
    for (size_t i = 0; i < layers.size(); ++i) {
      // A new task starts from its untouched random scores, whatever came before.
      ASSERT_TRUE(torch::equal(layers[i].second->scores()[static_cast<size_t>(t)],
                               initial_scores[i * kTasks + static_cast<size_t>(t)]))
          << layers[i].first << " task " << t;
    }
    std::vector<torch::Tensor> at_start;  // every layer's S_0 .. S_{t-1} (consolidated)
    for (const auto& [name, layer] : layers) {
      for (int j = 0; j < t; ++j)
        at_start.push_back(layer->scores()[static_cast<size_t>(j)].clone());
    }
    for (int round = 0; round < 3; ++round) {
      const rl::PpoSamples samples = Samples(t, round);
      rl::PpoIterationStats stats;
      ppo.Update(samples, {}, stats);
      EXPECT_GT(stats.grad_norm, options.gradient_clip);  // the clipping is exercised
      ReferenceUpdate(*reference, rmsprop, samples, options, reference_shuffle, c.zero);
    }
    for (size_t i = 0; i < layers.size(); ++i) {
      const auto& a = layers[i].second;
      const auto& b = reference_layers[i].second;
      for (int j = 0; j < kTasks; ++j) {
        EXPECT_TRUE(torch::allclose(a->scores()[static_cast<size_t>(j)],
                                    b->scores()[static_cast<size_t>(j)], 1e-4, 1e-6))
            << layers[i].first << " S_" << j << " after task " << t << ": max |Δ| = "
            << (a->scores()[static_cast<size_t>(j)] - b->scores()[static_cast<size_t>(j)])
                   .abs()
                   .max()
                   .item<double>();
      }
      if (a->beta().defined()) {
        EXPECT_TRUE(torch::allclose(a->beta(), b->beta(), 1e-4, 1e-6))
            << layers[i].first << " β after task " << t;
      }
      // The scores moved on this task only: earlier ones are frozen, later ones untouched.
      for (int j = 0; j < t; ++j) {
        EXPECT_TRUE(torch::equal(a->scores()[static_cast<size_t>(j)],
                                 at_start[i * static_cast<size_t>(t) + static_cast<size_t>(j)]));
      }
      for (int j = t + 1; j < kTasks; ++j) {
        EXPECT_TRUE(torch::equal(a->scores()[static_cast<size_t>(j)],
                                 initial_scores[i * kTasks + static_cast<size_t>(j)]));
      }
      EXPECT_FALSE(torch::equal(a->scores()[static_cast<size_t>(t)],
                                initial_scores[i * kTasks + static_cast<size_t>(t)]));
    }
    ours->EndTask();
    reference->EndTask();
  }
  EXPECT_EQ(ours->num_tasks_learned(), kTasks);
}

INSTANTIATE_TEST_SUITE_P(
    Masks, MaskLifecycle,
    ::testing::Values(Case{nn::MaskCombination::kLinear, ZeroGrad::kZeroTensor},
                      Case{nn::MaskCombination::kLinear, ZeroGrad::kNone},
                      Case{nn::MaskCombination::kBalancedLinear, ZeroGrad::kZeroTensor},
                      Case{nn::MaskCombination::kRandom, ZeroGrad::kZeroTensor}));

}  // namespace mask_lifecycle_test
}  // namespace
}  // namespace neuromod::systems::masks
