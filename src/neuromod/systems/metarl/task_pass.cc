#include "neuromod/systems/metarl/task_pass.h"

#include "neuromod/core/error.h"
#include "neuromod/rl/advantages.h"

namespace neuromod::metarl {

void FitBaseline(const TaskRollouts& r, double gamma, rl::LinearFeatureBaseline& baseline) {
  std::vector<float> returns(static_cast<size_t>(r.steps * r.batch));
  rl::DiscountedReturns(r.rewards.data(), r.mask.data(), r.steps, r.batch, gamma, returns.data());
  baseline.Fit(r.observations.data(), returns.data(), r.mask.data(), r.steps, r.batch);
}

void Advantages(const TaskRollouts& r, const rl::LinearFeatureBaseline& baseline, double gamma,
                double tau, std::vector<float>& advantages) {
  const int64_t n = r.steps * r.batch;
  // The reference's `gae`: V·mask padded with one zero row, continues = 1 everywhere (padding has
  // zero reward and value), i.e. rl/advantages' c = 1 case.
  std::vector<float> values(static_cast<size_t>(n + r.batch), 0.0f), continues(n, 1.0f), returns(n),
      raw(n);
  baseline.Predict(r.observations.data(), r.mask.data(), r.steps, r.batch, values.data());
  for (int64_t i = 0; i < n; ++i) values[static_cast<size_t>(i)] *= r.mask[static_cast<size_t>(i)];
  rl::AdvantageInputs in;
  in.steps = r.steps;
  in.columns = r.batch;
  in.rewards = r.rewards.data();
  in.continues = continues.data();
  in.values = values.data();
  rl::AdvantageOptions options;
  options.gamma = gamma;
  options.tau = tau;
  options.use_gae = true;
  rl::ComputeReturnsAndAdvantages(in, options, returns.data(), raw.data());
  advantages.resize(static_cast<size_t>(n));
  rl::MaskedWeightedNormalize(raw.data(), r.mask.data(), n, advantages.data());
}

void PackRows(const TaskRollouts& r, const std::vector<float>& advantages, double coef_scale,
              double kappa_scale, PackedRows& out) {
  NEUROMOD_CHECK(static_cast<int64_t>(advantages.size()) == r.steps * r.batch,
                 "PackRows: advantages do not match the rollouts");
  out.rows = r.valid_steps();
  const auto rows = static_cast<size_t>(out.rows);
  out.obs.resize(rows * static_cast<size_t>(r.obs_dim));
  out.actions.resize(rows * static_cast<size_t>(r.action_values));
  out.coef.resize(rows);
  out.kappa.resize(rows);
  out.old_log_prob.assign(rows, 0.0);
  size_t k = 0;
  for (int64_t t = 0; t < r.steps; ++t) {
    for (int64_t b = 0; b < r.batch; ++b) {
      const int64_t i = t * r.batch + b;
      if (r.mask[static_cast<size_t>(i)] == 0.0f) continue;
      const auto len = static_cast<double>(r.lengths[static_cast<size_t>(b)]);
      std::copy_n(r.observations.begin() + i * r.obs_dim, r.obs_dim,
                  out.obs.begin() + static_cast<int64_t>(k) * r.obs_dim);
      std::copy_n(r.actions.begin() + i * r.action_values, r.action_values,
                  out.actions.begin() + static_cast<int64_t>(k) * r.action_values);
      out.coef[k] = static_cast<float>(coef_scale * advantages[static_cast<size_t>(i)] / len);
      out.kappa[k] = static_cast<float>(kappa_scale / len);
      ++k;
    }
  }
  NEUROMOD_CHECK(k == rows, "PackRows: mask and lengths disagree");
}

}  // namespace neuromod::metarl
