#include "neuromod/systems/metarl/pearl/fast/pearl_step.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "neuromod/core/error.h"
#include "neuromod/core/parallel.h"

namespace neuromod::metarl::fast {
namespace pearl_step_internal {

// The reference path's constants (pearl_posterior.h kPearlMinVariance, tanh_gaussian_policy.h
// kLogStdMin/kLogStdMax/kTanhEpsilon; checked equal in pearl_step_test).
constexpr float kMinVariance = 1e-7f;
constexpr float kLogStdMin = -20.0f, kLogStdMax = 2.0f;
constexpr float kTanhEpsilon = 1e-6f;
const float kHalfLog2Pi = static_cast<float>(0.5 * std::log(2.0 * M_PI));

// torch.nn.functional.softplus (β = 1, threshold 20) and its derivative.
float Softplus(float x) { return x > 20.0f ? x : std::log1p(std::exp(x)); }
float SoftplusGrad(float x) {
  if (x > 20.0f) return 1.0f;
  const float z = std::exp(x);
  return z / (z + 1.0f);
}

// Rows [obs | extra columns…] side by side into `out` [rows, Σ widths].
void Concat(int64_t rows, const std::vector<std::pair<const float*, int64_t>>& parts,
            std::vector<float>& out) {
  int64_t width = 0;
  for (const auto& p : parts) width += p.second;
  out.resize(static_cast<size_t>(rows * width));
  for (int64_t r = 0; r < rows; ++r) {
    float* row = out.data() + r * width;
    for (const auto& [data, w] : parts) {
      std::copy_n(data + r * w, w, row);
      row += w;
    }
  }
}

}  // namespace pearl_step_internal

struct PearlStep::Work {
  const PearlStepBatch* batch = nullptr;
  int64_t rows = 0;
  // Inputs: [s, a, z], [s, z̄] (V and the actor), [s', z̄], [s, ã, z̄].
  std::vector<float> q_in, v_in, vt_in, new_in, z_rows;
  DenseNetPass enc, q1, q2, v, vt, pi, q1_new, q2_new;
  // Posterior: clamped variances of every context row, per-task mean / variance / z.
  std::vector<float> var_rows, mean, var, z, sum_mu;  // sum_mu: Σ_n μ_n / σ²_n
  // Targets and the actor's sample.
  std::vector<float> q_target, log_std, u, action, log_pi, min_q, v_target;
  std::vector<uint8_t> min_first;  // 2: Q1 < Q2, 0: Q2 < Q1, 1: tie (half each)
  // Gradients of inputs / heads.
  std::vector<float> d_q1, d_q2, d_in1, d_in2, d_v, d_new1, d_new2, d_new_in1, d_new_in2;
  std::vector<float> d_mean, d_log_std, d_enc;
  double qf_loss = 0, vf_loss = 0, policy_loss = 0, kl = 0;
};

PearlStep::PearlStep(const PearlStepShapes& shapes, const PearlStepHyper& hyper)
    : shapes_(shapes), hyper_(hyper), work_(std::make_unique<Work>()) {
  NEUROMOD_CHECK(shapes.obs_dim > 0 && shapes.action_dim > 0 && shapes.latent > 0,
                 "PearlStep: empty shapes");
  const int64_t o = shapes.obs_dim, a = shapes.action_dim, l = shapes.latent;
  const std::vector<int64_t> hidden(3, shapes.net_size);
  nets_[kEncoder] = std::make_unique<DenseNet>(
      DenseNetSpec{shapes.context_dim(), std::vector<int64_t>(3, shapes.encoder_size), 0, {2 * l}});
  nets_[kQ1] = std::make_unique<DenseNet>(DenseNetSpec{o + a + l, hidden, 0, {1}});
  nets_[kQ2] = std::make_unique<DenseNet>(DenseNetSpec{o + a + l, hidden, 0, {1}});
  nets_[kV] = std::make_unique<DenseNet>(DenseNetSpec{o + l, hidden, 0, {1}});
  nets_[kTargetV] = std::make_unique<DenseNet>(DenseNetSpec{o + l, hidden, 0, {1}});
  nets_[kPolicy] = std::make_unique<DenseNet>(DenseNetSpec{o + l, hidden, shapes.nm_size, {a, a}});
  const double lr[kPearlNets] = {hyper.context_lr, hyper.qf_lr, hyper.qf_lr,
                                 hyper.vf_lr,      0.0,         hyper.policy_lr};
  for (int n = 0; n < kPearlNets; ++n) {
    params_[n].assign(static_cast<size_t>(nets_[n]->num_parameters()), 0.0f);
    grads_[n].assign(params_[n].size(), 0.0f);
    adam_[n].lr = lr[n];
  }
}

PearlStep::~PearlStep() = default;

void PearlStep::set_threads(int threads) {
  NEUROMOD_CHECK(threads >= 1, "PearlStep: threads must be >= 1");
  pool_ = threads > 1 ? std::make_unique<ThreadPool>(threads) : nullptr;
}

void PearlStep::RunStage(const std::vector<void (PearlStep::*)(Work&)>& parts, Work& w) {
  if (pool_ == nullptr || parts.size() == 1) {
    for (auto part : parts) (this->*part)(w);
    return;
  }
  pool_->ParallelFor(static_cast<int64_t>(parts.size()),
                     [&](int64_t i, int) { (this->*parts[static_cast<size_t>(i)])(w); });
}

void PearlStep::Posterior(Work& w) {
  using pearl_step_internal::kMinVariance;
  using pearl_step_internal::Softplus;
  const PearlStepBatch& b = *w.batch;
  const int64_t t = b.tasks, n = b.context, l = shapes_.latent;
  nets_[kEncoder]->Forward(params_[kEncoder].data(), b.context_rows, t * n, w.enc);
  const std::vector<float>& out = w.enc.heads[0];  // [T·N, 2L]: μ | raw σ²
  w.var_rows.resize(static_cast<size_t>(t * n * l));
  w.mean.assign(static_cast<size_t>(t * l), 0.0f);
  w.var.assign(static_cast<size_t>(t * l), 0.0f);
  w.sum_mu.assign(static_cast<size_t>(t * l), 0.0f);
  w.z.resize(static_cast<size_t>(t * l));
  for (int64_t task = 0; task < t; ++task) {
    float* precision = w.var.data() + task * l;  // Σ 1/σ², then inverted
    float* sum_mu = w.sum_mu.data() + task * l;
    for (int64_t r = task * n; r < (task + 1) * n; ++r) {
      const float* row = out.data() + r * 2 * l;
      for (int64_t k = 0; k < l; ++k) {
        const float v = std::max(Softplus(row[l + k]), kMinVariance);
        w.var_rows[static_cast<size_t>(r * l + k)] = v;
        precision[k] += 1.0f / v;
        sum_mu[k] += row[k] / v;
      }
    }
    for (int64_t k = 0; k < l; ++k) {
      const size_t i = static_cast<size_t>(task * l + k);
      w.var[i] = 1.0f / w.var[i];
      w.mean[i] = w.var[i] * w.sum_mu[i];
      w.z[i] = w.mean[i] + std::sqrt(w.var[i]) * b.z_noise[i];
    }
  }
  double kl = 0.0;
  for (size_t i = 0; i < w.mean.size(); ++i) {
    kl += 0.5 * (w.var[i] + w.mean[i] * w.mean[i] - 1.0) - 0.5 * std::log(w.var[i]);
  }
  w.kl = kl;
}

void PearlStep::ForwardQ1(Work& w) {
  nets_[kQ1]->Forward(params_[kQ1].data(), w.q_in.data(), w.rows, w.q1);
}
void PearlStep::ForwardQ2(Work& w) {
  nets_[kQ2]->Forward(params_[kQ2].data(), w.q_in.data(), w.rows, w.q2);
}
void PearlStep::ForwardV(Work& w) {
  nets_[kV]->Forward(params_[kV].data(), w.v_in.data(), w.rows, w.v);
}
void PearlStep::ForwardTargetV(Work& w) {
  nets_[kTargetV]->Forward(params_[kTargetV].data(), w.vt_in.data(), w.rows, w.vt);
}
void PearlStep::ForwardPolicy(Work& w) {
  nets_[kPolicy]->Forward(params_[kPolicy].data(), w.v_in.data(), w.rows, w.pi);
}

namespace pearl_step_internal {
// ∂/∂q of mean((q − y)²) and the critic's backward with ∂/∂input, then its Adam step.
void CriticStep(const DenseNet& net, std::vector<float>& theta, std::vector<float>& grad,
                AdamState& adam, DenseNetPass& pass, const std::vector<float>& target,
                std::vector<float>& d_q, std::vector<float>& d_in) {
  const int64_t rows = pass.rows;
  d_q.resize(static_cast<size_t>(rows));
  const float scale = 2.0f / static_cast<float>(rows);
  for (int64_t r = 0; r < rows; ++r) d_q[r] = scale * (pass.heads[0][r] - target[r]);
  std::fill(grad.begin(), grad.end(), 0.0f);
  d_in.resize(static_cast<size_t>(rows * net.spec().input));
  net.Backward(theta.data(), pass, {d_q.data()}, grad.data(), d_in.data());
  adam.Step(theta.data(), grad.data(), static_cast<int64_t>(theta.size()));
}
}  // namespace pearl_step_internal

void PearlStep::CriticStepQ1(Work& w) {
  pearl_step_internal::CriticStep(*nets_[kQ1], params_[kQ1], grads_[kQ1], adam_[kQ1], w.q1,
                                  w.q_target, w.d_q1, w.d_in1);
}
void PearlStep::CriticStepQ2(Work& w) {
  pearl_step_internal::CriticStep(*nets_[kQ2], params_[kQ2], grads_[kQ2], adam_[kQ2], w.q2,
                                  w.q_target, w.d_q2, w.d_in2);
}

void PearlStep::EncoderStep(Work& w) {
  using pearl_step_internal::kMinVariance;
  using pearl_step_internal::SoftplusGrad;
  const PearlStepBatch& b = *w.batch;
  const int64_t t = b.tasks, n = b.context, l = shapes_.latent, rows_per_task = b.batch;
  const int64_t in = nets_[kQ1]->spec().input, z_col = in - l;
  const auto lambda = static_cast<float>(hyper_.kl_lambda);
  w.d_enc.assign(static_cast<size_t>(t * n * 2 * l), 0.0f);
  const std::vector<float>& out = w.enc.heads[0];
  for (int64_t task = 0; task < t; ++task) {
    for (int64_t k = 0; k < l; ++k) {
      const size_t i = static_cast<size_t>(task * l + k);
      // ∂/∂z from both critics, summed over the task's rows (z is repeated B times).
      float dz = 0.0f;
      for (int64_t r = task * rows_per_task; r < (task + 1) * rows_per_task; ++r) {
        dz += w.d_in1[static_cast<size_t>(r * in + z_col + k)];
        dz += w.d_in2[static_cast<size_t>(r * in + z_col + k)];
      }
      const float var = w.var[i], mean = w.mean[i];
      const float sd = std::sqrt(var);
      // z = μ + σ ε and λ·KL with KL = ½(σ² + μ² − 1) − ½ log σ².
      const float d_mean = dz + lambda * mean;
      float d_var = dz * b.z_noise[i] * 0.5f / sd + lambda * 0.5f * (1.0f - 1.0f / var);
      // μ = σ² S with S = Σ μ_n / σ²_n; σ² = 1 / P with P = Σ 1/σ²_n.
      d_var += d_mean * w.sum_mu[i];
      const float d_sum_mu = d_mean * var;
      const float d_precision = -d_var * var * var;
      for (int64_t r = task * n; r < (task + 1) * n; ++r) {
        const float* row = out.data() + r * 2 * l;
        float* d_row = w.d_enc.data() + r * 2 * l;
        const float v = w.var_rows[static_cast<size_t>(r * l + k)];
        d_row[k] = d_sum_mu / v;
        const float d_v = -(d_precision + d_sum_mu * row[k]) / (v * v);
        const float raw = row[l + k];
        // clamp(·, min) passes the gradient where softplus(raw) ≥ min.
        const bool passes = pearl_step_internal::Softplus(raw) >= kMinVariance;
        d_row[l + k] = passes ? d_v * SoftplusGrad(raw) : 0.0f;
      }
    }
  }
  std::vector<float>& grad = grads_[kEncoder];
  std::fill(grad.begin(), grad.end(), 0.0f);
  nets_[kEncoder]->Backward(params_[kEncoder].data(), w.enc, {w.d_enc.data()}, grad.data(),
                            nullptr);
  adam_[kEncoder].Step(params_[kEncoder].data(), grad.data(), static_cast<int64_t>(grad.size()));
}

void PearlStep::NewQ1(Work& w) {
  nets_[kQ1]->Forward(params_[kQ1].data(), w.new_in.data(), w.rows, w.q1_new);
}
void PearlStep::NewQ2(Work& w) {
  nets_[kQ2]->Forward(params_[kQ2].data(), w.new_in.data(), w.rows, w.q2_new);
}

void PearlStep::ValueStep(Work& w) {
  const int64_t rows = w.rows;
  w.d_v.resize(static_cast<size_t>(rows));
  const float scale = 2.0f / static_cast<float>(rows);
  for (int64_t r = 0; r < rows; ++r) w.d_v[r] = scale * (w.v.heads[0][r] - w.v_target[r]);
  std::vector<float>& grad = grads_[kV];
  std::fill(grad.begin(), grad.end(), 0.0f);
  nets_[kV]->Backward(params_[kV].data(), w.v, {w.d_v.data()}, grad.data(), nullptr);
  adam_[kV].Step(params_[kV].data(), grad.data(), static_cast<int64_t>(grad.size()));
  // rlkit: target · (1 − τ) + source · τ.
  const auto keep = static_cast<float>(1.0 - hyper_.soft_target_tau);
  const auto tau = static_cast<float>(hyper_.soft_target_tau);
  std::vector<float>& target = params_[kTargetV];
  const std::vector<float>& source = params_[kV];
  for (size_t k = 0; k < target.size(); ++k) target[k] = target[k] * keep + source[k] * tau;
}

namespace pearl_step_internal {
// ∂(−mean min Q)/∂q for the critic that is the minimum (half each on a tie), then ∂/∂input.
void ActionGrad(const DenseNet& net, const std::vector<float>& theta, DenseNetPass& pass,
                const std::vector<uint8_t>& min_first, bool first, std::vector<float>& d_q,
                std::vector<float>& d_in) {
  const int64_t rows = pass.rows;
  d_q.resize(static_cast<size_t>(rows));
  const float g = -1.0f / static_cast<float>(rows);
  for (int64_t r = 0; r < rows; ++r) {
    const uint8_t m = min_first[static_cast<size_t>(r)];
    d_q[r] = m == 1 ? 0.5f * g : ((m == 2) == first ? g : 0.0f);
  }
  d_in.resize(static_cast<size_t>(rows * net.spec().input));
  net.Backward(theta.data(), pass, {d_q.data()}, nullptr, d_in.data());
}
}  // namespace pearl_step_internal

void PearlStep::ActionGradQ1(Work& w) {
  pearl_step_internal::ActionGrad(*nets_[kQ1], params_[kQ1], w.q1_new, w.min_first, true, w.d_new1,
                                  w.d_new_in1);
}
void PearlStep::ActionGradQ2(Work& w) {
  pearl_step_internal::ActionGrad(*nets_[kQ2], params_[kQ2], w.q2_new, w.min_first, false, w.d_new2,
                                  w.d_new_in2);
}

void PearlStep::PolicyStep(Work& w) {
  using pearl_step_internal::kLogStdMax;
  using pearl_step_internal::kLogStdMin;
  using pearl_step_internal::kTanhEpsilon;
  const int64_t rows = w.rows, a_dim = shapes_.action_dim, o = shapes_.obs_dim;
  const int64_t in = nets_[kQ1]->spec().input;
  const auto n = static_cast<size_t>(rows * a_dim);
  const std::vector<float>& mean = w.pi.heads[0];
  const std::vector<float>& raw_log_std = w.pi.heads[1];
  w.d_mean.resize(n);
  w.d_log_std.resize(n);
  const float d_log_pi = 1.0f / static_cast<float>(rows);
  const float mean_reg =
      static_cast<float>(2.0 * hyper_.policy_mean_reg_weight) / static_cast<float>(rows * a_dim);
  const float std_reg =
      static_cast<float>(2.0 * hyper_.policy_std_reg_weight) / static_cast<float>(rows * a_dim);
  const float* noise = w.batch->action_noise;
  for (int64_t r = 0; r < rows; ++r) {
    for (int64_t j = 0; j < a_dim; ++j) {
      const size_t k = static_cast<size_t>(r * a_dim + j);
      const float ls = w.log_std[k], mu = mean[k], u = w.u[k], act = w.action[k];
      const float sd = std::exp(ls), var = std::exp(2.0f * ls), x = u - mu;
      const float one_minus = 1.0f - act * act;
      const auto col = static_cast<size_t>(r * in + o + j);
      const float d_action = w.d_new_in1[col] + w.d_new_in2[col];
      // log π = Σ −(u − μ)²/(2σ²) − log σ − ½ log 2π − log(1 − a² + ε), a = tanh u.
      const float du = d_log_pi * (-x / var + 2.0f * act * one_minus / (one_minus + kTanhEpsilon)) +
                       d_action * one_minus;
      w.d_mean[k] = d_log_pi * (x / var) + du + mean_reg * mu;
      const float d_ls = d_log_pi * (x * x / var - 1.0f) + du * sd * noise[k] + std_reg * ls;
      const float raw = raw_log_std[k];
      w.d_log_std[k] = raw >= kLogStdMin && raw <= kLogStdMax ? d_ls : 0.0f;
    }
  }
  std::vector<float>& grad = grads_[kPolicy];
  std::fill(grad.begin(), grad.end(), 0.0f);
  nets_[kPolicy]->Backward(params_[kPolicy].data(), w.pi, {w.d_mean.data(), w.d_log_std.data()},
                           grad.data(), nullptr);
  adam_[kPolicy].Step(params_[kPolicy].data(), grad.data(), static_cast<int64_t>(grad.size()));
}

PearlStepLosses PearlStep::Step(const PearlStepBatch& batch) {
  using pearl_step_internal::Concat;
  using pearl_step_internal::kHalfLog2Pi;
  using pearl_step_internal::kLogStdMax;
  using pearl_step_internal::kLogStdMin;
  using pearl_step_internal::kTanhEpsilon;
  NEUROMOD_CHECK(batch.tasks > 0 && batch.batch > 0 && batch.context > 0,
                 "PearlStep: empty batch (the fast step needs context)");
  NEUROMOD_CHECK(batch.z_noise != nullptr && batch.action_noise != nullptr,
                 "PearlStep: the noise draws are the caller's");
  Work& w = *work_;
  w.batch = &batch;
  const int64_t t = batch.tasks, bsz = batch.batch, rows = t * bsz;
  const int64_t o = shapes_.obs_dim, a_dim = shapes_.action_dim, l = shapes_.latent;
  w.rows = rows;

  // 1. Posterior and z (one per task, repeated over its rows).
  Posterior(w);
  w.z_rows.resize(static_cast<size_t>(rows * l));
  for (int64_t r = 0; r < rows; ++r)
    std::copy_n(w.z.data() + (r / bsz) * l, l, w.z_rows.data() + r * l);
  Concat(rows, {{batch.obs, o}, {batch.actions, a_dim}, {w.z_rows.data(), l}}, w.q_in);
  Concat(rows, {{batch.obs, o}, {w.z_rows.data(), l}}, w.v_in);
  Concat(rows, {{batch.next_obs, o}, {w.z_rows.data(), l}}, w.vt_in);

  // 2. Forward passes (the actor's, the longest with the NM trunk, handed out first).
  RunStage({&PearlStep::ForwardPolicy, &PearlStep::ForwardQ1, &PearlStep::ForwardQ2,
            &PearlStep::ForwardV, &PearlStep::ForwardTargetV},
           w);
  // Q target r·scale + (1 − done)·γ·V̄(s', z).
  w.q_target.resize(static_cast<size_t>(rows));
  const auto scale = static_cast<float>(hyper_.reward_scale);
  const auto discount = static_cast<float>(hyper_.discount);
  for (int64_t r = 0; r < rows; ++r) {
    w.q_target[r] =
        batch.rewards[r] * scale + (1.0f - batch.terminals[r]) * discount * w.vt.heads[0][r];
  }
  // The actor's reparameterised sample and log π.
  const auto n = static_cast<size_t>(rows * a_dim);
  w.log_std.resize(n);
  w.u.resize(n);
  w.action.resize(n);
  w.log_pi.assign(static_cast<size_t>(rows), 0.0f);
  for (int64_t r = 0; r < rows; ++r) {
    float lp = 0.0f;
    for (int64_t j = 0; j < a_dim; ++j) {
      const size_t k = static_cast<size_t>(r * a_dim + j);
      const float ls = std::clamp(w.pi.heads[1][k], kLogStdMin, kLogStdMax);
      const float mu = w.pi.heads[0][k];
      w.log_std[k] = ls;
      w.u[k] = mu + std::exp(ls) * batch.action_noise[k];
      w.action[k] = std::tanh(w.u[k]);
      const float x = w.u[k] - mu, var = std::exp(2.0f * ls);
      lp += -(x * x) / (2.0f * var) - ls - kHalfLog2Pi -
            std::log(1.0f - w.action[k] * w.action[k] + kTanhEpsilon);
    }
    w.log_pi[static_cast<size_t>(r)] = lp;
  }
  Concat(rows, {{batch.obs, o}, {w.action.data(), a_dim}, {w.z_rows.data(), l}}, w.new_in);
  double qf = 0.0;
  {
    double s1 = 0.0, s2 = 0.0;
    for (int64_t r = 0; r < rows; ++r) {
      const double d1 = w.q1.heads[0][r] - w.q_target[r], d2 = w.q2.heads[0][r] - w.q_target[r];
      s1 += d1 * d1;
      s2 += d2 * d2;
    }
    qf = s1 / static_cast<double>(rows) + s2 / static_cast<double>(rows);
  }

  // 3. Critic and encoder steps; 4. the updated critics on the actor's actions.
  RunStage({&PearlStep::CriticStepQ1, &PearlStep::CriticStepQ2}, w);
  RunStage({&PearlStep::EncoderStep, &PearlStep::NewQ1, &PearlStep::NewQ2}, w);
  w.min_q.resize(static_cast<size_t>(rows));
  w.min_first.resize(static_cast<size_t>(rows));
  w.v_target.resize(static_cast<size_t>(rows));
  double vf = 0.0, entropy = 0.0;
  for (int64_t r = 0; r < rows; ++r) {
    const float q1 = w.q1_new.heads[0][r], q2 = w.q2_new.heads[0][r];
    w.min_q[r] = std::min(q1, q2);
    w.min_first[r] = q1 < q2 ? 2 : (q2 < q1 ? 0 : 1);
    w.v_target[r] = w.min_q[r] - w.log_pi[r];
    const double d = w.v.heads[0][r] - w.v_target[r];
    vf += d * d;
    entropy += w.log_pi[r] - w.min_q[r];
  }
  vf /= static_cast<double>(rows);
  entropy /= static_cast<double>(rows);
  double mean_sq = 0.0, log_std_sq = 0.0;
  for (size_t k = 0; k < n; ++k) {
    mean_sq += static_cast<double>(w.pi.heads[0][k]) * w.pi.heads[0][k];
    log_std_sq += static_cast<double>(w.log_std[k]) * w.log_std[k];
  }
  // 5. Value (and target) and actor steps.
  RunStage({&PearlStep::ActionGradQ1, &PearlStep::ActionGradQ2}, w);
  RunStage({&PearlStep::PolicyStep, &PearlStep::ValueStep}, w);

  PearlStepLosses out;
  out.qf_loss = qf;
  out.vf_loss = vf;
  out.policy_loss = entropy + hyper_.policy_mean_reg_weight * mean_sq / static_cast<double>(n) +
                    hyper_.policy_std_reg_weight * log_std_sq / static_cast<double>(n);
  out.kl_div = w.kl;
  double mu_abs = 0.0, var0 = 0.0;
  for (int64_t k = 0; k < l; ++k) {
    mu_abs += std::abs(w.mean[static_cast<size_t>(k)]);
    var0 += w.var[static_cast<size_t>(k)];
  }
  out.z_mean_abs = mu_abs / static_cast<double>(l);
  out.z_variance = var0 / static_cast<double>(l);
  return out;
}

}  // namespace neuromod::metarl::fast
