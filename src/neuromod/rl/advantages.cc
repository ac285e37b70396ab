#include "neuromod/rl/advantages.h"

#include <cmath>

#include "neuromod/core/error.h"

namespace neuromod::rl {

void ComputeReturnsAndAdvantages(const AdvantageInputs& in, const AdvantageOptions& options,
                                 float* returns, float* advantages) {
  NEUROMOD_CHECK(in.steps >= 0 && in.columns >= 0 && in.rewards && in.continues && in.values,
                 "ComputeReturnsAndAdvantages: incomplete inputs");
  const int64_t n = in.columns;
  const float g = static_cast<float>(options.gamma);
  const float gt = static_cast<float>(options.gamma * options.tau);
  const float* r = in.rewards;
  const float* c = in.continues;
  const float* v = in.values;
  const float* u = in.truncation_values;
  for (int64_t w = 0; w < n; ++w) {
    float running_return = v[in.steps * n + w];
    float running_adv = 0.0f;
    for (int64_t t = in.steps - 1; t >= 0; --t) {
      const int64_t i = t * n + w;
      // Two spellings so that the reference case (no truncation values) keeps its exact float
      // operation order.
      if (u == nullptr) {
        running_return = r[i] + g * c[i] * running_return;
      } else {
        running_return = r[i] + g * (c[i] * running_return + u[i]);
      }
      returns[i] = running_return;
      if (options.use_gae) {
        const float delta = u == nullptr ? r[i] + g * c[i] * v[i + n] - v[i]
                                         : r[i] + g * (c[i] * v[i + n] + u[i]) - v[i];
        running_adv = running_adv * gt * c[i] + delta;
      } else {
        running_adv = running_return - v[i];
      }
      advantages[i] = running_adv;
    }
  }
}

void MaskedWeightedNormalize(const float* advantages, const float* mask, int64_t n, float* out) {
  double weight = 0.0, sum = 0.0;
  for (int64_t i = 0; i < n; ++i) {
    weight += mask[i];
    sum += static_cast<double>(advantages[i]) * mask[i];
  }
  NEUROMOD_CHECK(weight > 0.0, "MaskedWeightedNormalize: the mask selects no entry");
  const double mean = sum / weight;
  double squares = 0.0;
  for (int64_t i = 0; i < n; ++i) {
    const double o = static_cast<double>(advantages[i]) * mask[i] - mean;
    squares += o * o * mask[i];
  }
  const double sigma = std::sqrt(squares / weight);
  for (int64_t i = 0; i < n; ++i) {
    out[i] =
        static_cast<float>((static_cast<double>(advantages[i]) * mask[i] - mean) / (sigma + 1e-8));
  }
}

}  // namespace neuromod::rl
