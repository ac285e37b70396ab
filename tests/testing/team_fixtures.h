// Shared check of the team path (nn/fused_mlp.h SetTeam, rl/flat_rmsprop.h SetTeam): a few
// hand-differentiated forward/backward/RMSprop steps on minibatches of 8, returning every output,
// gradient and final parameter, so that runs on teams of different sizes can be compared bit for
// bit.
#ifndef NEUROMOD_TESTS_TESTING_TEAM_FIXTURES_H_
#define NEUROMOD_TESTS_TESTING_TEAM_FIXTURES_H_

#include <bit>
#include <cstdint>
#include <vector>

#include "neuromod/core/rng.h"
#include "neuromod/core/spin_team.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/actor_critic.h"
#include "neuromod/rl/flat_rmsprop.h"

namespace neuromod::testing {

// `net` must take `input` features; `team` may be nullptr (the calling thread alone).
inline std::vector<uint32_t> TeamStepBits(rl::ActorCriticImpl& net, int64_t input, SpinTeam* team) {
  constexpr int64_t kRows = 8;
  const int64_t actions = net.manual_num_actions();
  rl::FlatRmsprop optimizer(net.TrainableParameters(), rl::RmspropOptions().lr(1e-2));
  net.SetTeam(team);
  optimizer.SetTeam(team);
  Rng rng(7);
  auto fill = [&](std::vector<float>& v) {
    for (float& x : v) x = static_cast<float>(rng.Uniform() * 2.0 - 1.0);
  };
  std::vector<float> states(static_cast<size_t>(kRows * input)),
      logits(static_cast<size_t>(kRows * actions)), values(kRows),
      grad_logits(static_cast<size_t>(kRows * actions)), grad_values(kRows);
  std::vector<uint32_t> bits;
  auto append = [&](const float* p, int64_t n) {
    for (int64_t k = 0; k < n; ++k) bits.push_back(std::bit_cast<uint32_t>(p[k]));
  };
  for (int step = 0; step < 4; ++step) {
    fill(states);
    optimizer.ZeroGrad();
    net.ManualForward(states.data(), kRows, logits.data(), values.data());
    append(logits.data(), kRows * actions);
    append(values.data(), kRows);
    fill(grad_logits);
    fill(grad_values);
    net.ManualBackward(grad_logits.data(), grad_values.data());
    append(optimizer.flat_grad().data_ptr<float>(), optimizer.flat_grad().numel());
    optimizer.ClipGradNorm(0.5);  // small, so that the clipping pass runs too
    optimizer.Step();
  }
  append(optimizer.flat_params().data_ptr<float>(), optimizer.flat_params().numel());
  net.SetTeam(nullptr);
  return bits;
}

}  // namespace neuromod::testing

#endif  // NEUROMOD_TESTS_TESTING_TEAM_FIXTURES_H_
