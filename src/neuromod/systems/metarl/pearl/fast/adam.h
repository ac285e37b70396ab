// Adam on a flat float vector with LibTorch 1.13's arithmetic (torch/csrc/api/src/optim/adam.cpp,
// no weight decay, no AMSGrad): m ← β₁m + (1 − β₁)g; v ← β₂v + (1 − β₂)g²;
// θ ← θ − (lr / (1 − β₁ᵗ)) · m / (√v / √(1 − β₂ᵗ) + ε) — the update PEARL's five optimisers take
// (rlkit `optim.Adam` with its defaults β = (0.9, 0.999), ε = 1e-8). Torch-free.
#ifndef NEUROMOD_SYSTEMS_METARL_PEARL_FAST_ADAM_H_
#define NEUROMOD_SYSTEMS_METARL_PEARL_FAST_ADAM_H_

#include <cmath>
#include <cstdint>
#include <vector>

namespace neuromod::metarl::fast {

struct AdamState {
  double lr = 3e-4, beta1 = 0.9, beta2 = 0.999, eps = 1e-8;
  int64_t step = 0;
  std::vector<float> exp_avg, exp_avg_sq;  // sized to the parameters on first use

  void Step(float* theta, const float* grad, int64_t n) {
    if (exp_avg.size() != static_cast<size_t>(n)) {
      exp_avg.assign(static_cast<size_t>(n), 0.0f);
      exp_avg_sq.assign(static_cast<size_t>(n), 0.0f);
    }
    ++step;
    const double bias1 = 1.0 - std::pow(beta1, static_cast<double>(step));
    const double bias2 = 1.0 - std::pow(beta2, static_cast<double>(step));
    const auto b1 = static_cast<float>(beta1), one_minus_b1 = static_cast<float>(1.0 - beta1);
    const auto b2 = static_cast<float>(beta2), one_minus_b2 = static_cast<float>(1.0 - beta2);
    const auto bias2_sqrt = static_cast<float>(std::sqrt(bias2));
    const auto e = static_cast<float>(eps);
    const auto step_size = static_cast<float>(-(lr / bias1));
    for (int64_t i = 0; i < n; ++i) {
      const float g = grad[i];
      float& m = exp_avg[static_cast<size_t>(i)];
      float& v = exp_avg_sq[static_cast<size_t>(i)];
      m = m * b1 + one_minus_b1 * g;
      v = v * b2 + one_minus_b2 * (g * g);
      const float denom = std::sqrt(v) / bias2_sqrt + e;
      theta[i] = theta[i] + step_size * (m / denom);
    }
  }
};

}  // namespace neuromod::metarl::fast

#endif  // NEUROMOD_SYSTEMS_METARL_PEARL_FAST_ADAM_H_
