#include "neuromod/systems/metarl/cavia/task_pass.h"

#include <cstring>
#include <unordered_map>

#include "neuromod/core/error.h"
#include "neuromod/rl/advantages.h"
#include "neuromod/systems/metarl/engine/row_hash.h"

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

RowDedup ParseRowDedup(const std::string& name) {
  if (name == "auto") return RowDedup::kAuto;
  if (name == "on") return RowDedup::kOn;
  if (name == "off") return RowDedup::kOff;
  throw UsageError("unknown row aggregation '" + name + "'; allowed: auto, on, off");
}

std::string RowDedupName(RowDedup mode) {
  switch (mode) {
    case RowDedup::kAuto:
      return "auto";
    case RowDedup::kOn:
      return "on";
    case RowDedup::kOff:
      return "off";
  }
  return "?";
}

void PackRows(const TaskRollouts& r, const std::vector<float>& advantages, double coef_scale,
              double kappa_scale, PackedRows& out, RowDedup dedup) {
  NEUROMOD_CHECK(static_cast<int64_t>(advantages.size()) == r.steps * r.batch,
                 "PackRows: advantages do not match the rollouts");
  const int64_t od = r.obs_dim, av = r.action_values;
  out.steps = r.valid_steps();
  out.rows = out.steps;
  const auto rows = static_cast<size_t>(out.rows);
  out.obs.resize(rows * static_cast<size_t>(od));
  out.actions.resize(rows * static_cast<size_t>(av));
  std::vector<double> coef(rows), kappa(rows);
  size_t k = 0;
  for (int64_t t = 0; t < r.steps; ++t) {
    for (int64_t b = 0; b < r.batch; ++b) {
      const int64_t i = t * r.batch + b;
      if (r.mask[static_cast<size_t>(i)] == 0.0f) continue;
      const auto len = static_cast<double>(r.lengths[static_cast<size_t>(b)]);
      std::copy_n(r.observations.begin() + i * od, od,
                  out.obs.begin() + static_cast<int64_t>(k) * od);
      std::copy_n(r.actions.begin() + i * av, av,
                  out.actions.begin() + static_cast<int64_t>(k) * av);
      coef[k] = coef_scale * advantages[static_cast<size_t>(i)] / len;
      kappa[k] = kappa_scale / len;
      ++k;
    }
  }
  NEUROMOD_CHECK(k == rows, "PackRows: mask and lengths disagree");
  // Group byte-equal (observation, action) rows, in first-occurrence order.
  std::vector<int64_t> group(rows);
  std::vector<size_t> first;  // representative row of each group
  if (dedup != RowDedup::kOff) {
    std::unordered_multimap<uint64_t, int64_t> seen;
    seen.reserve(rows);
    for (size_t q = 0; q < rows; ++q) {
      const float* o = out.obs.data() + q * static_cast<size_t>(od);
      const float* a = out.actions.data() + q * static_cast<size_t>(av);
      const uint64_t h = HashFloats(HashFloats(kRowHashSeed, o, od), a, av);
      const auto next = static_cast<int64_t>(first.size());
      const int64_t g = FindOrAddRow(seen, h, next, [&](int64_t c) {
        const size_t rep = first[static_cast<size_t>(c)];
        return SameFloats(o, out.obs.data() + rep * static_cast<size_t>(od), od) &&
               SameFloats(a, out.actions.data() + rep * static_cast<size_t>(av), av);
      });
      if (g == next) first.push_back(q);
      group[q] = g;
    }
  }
  const auto distinct = static_cast<int64_t>(first.size());
  const bool aggregate = dedup != RowDedup::kOff && distinct < out.rows &&
                         (dedup == RowDedup::kOn || 10 * distinct <= 9 * out.rows);
  if (!aggregate) {
    out.coef.resize(rows);
    out.kappa.resize(rows);
    for (size_t q = 0; q < rows; ++q) {
      out.coef[q] = static_cast<float>(coef[q]);
      out.kappa[q] = static_cast<float>(kappa[q]);
    }
    out.old_log_prob.assign(rows, 0.0);
    return;
  }
  const auto groups = static_cast<size_t>(distinct);
  std::vector<double> coef_sum(groups, 0.0), kappa_sum(groups, 0.0);
  for (size_t q = 0; q < rows; ++q) {
    const auto g = static_cast<size_t>(group[q]);
    coef_sum[g] += coef[q];
    kappa_sum[g] += kappa[q];
  }
  // Compact in place: representatives are in increasing row order, so row first[g] ≥ g.
  for (size_t g = 0; g < groups; ++g) {
    const size_t rep = first[g];
    if (rep != g) {
      std::copy_n(out.obs.begin() + static_cast<int64_t>(rep) * od, od,
                  out.obs.begin() + static_cast<int64_t>(g) * od);
      std::copy_n(out.actions.begin() + static_cast<int64_t>(rep) * av, av,
                  out.actions.begin() + static_cast<int64_t>(g) * av);
    }
  }
  out.rows = distinct;
  out.obs.resize(groups * static_cast<size_t>(od));
  out.actions.resize(groups * static_cast<size_t>(av));
  out.coef.resize(groups);
  out.kappa.resize(groups);
  for (size_t g = 0; g < groups; ++g) {
    out.coef[g] = static_cast<float>(coef_sum[g]);
    out.kappa[g] = static_cast<float>(kappa_sum[g]);
  }
  out.old_log_prob.assign(groups, 0.0);
}

}  // namespace neuromod::metarl
