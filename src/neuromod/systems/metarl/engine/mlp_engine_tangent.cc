// Forward-mode tangents of the MLP engine (see mlp_engine.h): TangentForward is the R-op of
// Forward, TangentBackward the R-op of Backward (forward-over-reverse).
#include <cstring>

#include "neuromod/core/error.h"
#include "neuromod/systems/metarl/engine/engine_kernels.h"
#include "neuromod/systems/metarl/engine/mlp_engine.h"
#include "neuromod/systems/metarl/engine/mlp_engine_internal.h"

namespace neuromod::metarl {

using engine_internal::ColumnSums;
using engine_internal::Grow;
using engine_internal::MaskPositive;
using engine_internal::Mm;

namespace {

// ∂(W x + b) for a layer whose input tangent is dx (may be null) and parameter tangent dθ (may
// be null), with the context part on layer 0: out[rows, units] =
//   dx W_xᵀ + x dW_xᵀ + [db + dW_c c + W_c dc].
void LinearTangent(int64_t rows, int64_t units, int64_t in, int64_t xw, int64_t ctx, const float* x,
                   const float* dx, const float* w, const float* dw, const float* db,
                   const float* c, const float* dc, std::vector<float>& bias, float* out,
                   const float* dc_rows = nullptr) {
  // The bias part first; the GEMMs accumulate onto it.
  float* b = Grow(bias, units);
  const bool any_bias = dw != nullptr || dc != nullptr;
  for (int64_t j = 0; j < units; ++j) {
    float v = 0.0f;
    if (dw != nullptr) {
      v = db[j];
      for (int64_t k = 0; k < ctx; ++k) v += dw[j * in + xw + k] * c[k];
    }
    if (dc != nullptr) {
      for (int64_t k = 0; k < ctx; ++k) v += w[j * in + xw + k] * dc[k];
    }
    b[j] = v;
  }
  float beta = 0.0f;
  if (any_bias || (dx == nullptr && dw == nullptr)) {
    engine_internal::SetRowBias(out, rows, units, b);
    beta = 1.0f;
  }
  if (dx != nullptr) {
    Mm(false, true, rows, units, xw, dx, xw, w, in, beta, out, units);
    beta = 1.0f;
  }
  if (dw != nullptr) Mm(false, true, rows, units, xw, x, xw, dw, in, beta, out, units);
  // Per-row context directions: out += dC W_cᵀ (out is initialised above in every case).
  if (dc_rows != nullptr && ctx > 0) {
    Mm(false, true, rows, units, ctx, dc_rows, ctx, w + xw, in, 1.0f, out, units);
  }
}

}  // namespace

void MlpEngine::TangentForward(const float* theta, const MlpActivations& act, const float* d_theta,
                               const float* d_context, MlpTangents& tan,
                               const float* d_context_rows) {
  const MlpSpec& s = layout_.spec();
  const bool soft = s.gate == nn::NMGate::kSoft;
  EnsureLayers(tan);
  const int64_t rows = act.rows;
  const float* dx = nullptr;
  auto param = [&](int64_t offset) { return d_theta != nullptr ? d_theta + offset : nullptr; };
  for (size_t l = 0; l < layout_.hidden().size(); ++l) {
    const HiddenLayerLayout& h = layout_.hidden()[l];
    const MlpActivations::Layer& L = act.layers[l];
    MlpTangents::Layer& T = tan.layers[l];
    const float* x = Input(act, l);
    const int64_t xw = InputWidth(l), n = rows * h.out;
    const int64_t ctx = l == 0 ? s.context_dim : 0;
    const float* dc = l == 0 ? d_context : nullptr;
    const float* dcr = l == 0 ? d_context_rows : nullptr;
    float* dy = Grow(T.dy, n);
    if (!s.neuromodulated()) {
      LinearTangent(rows, h.out, h.in, xw, ctx, x, dx, theta + h.std_weight, param(h.std_weight),
                    param(h.std_bias), act.context, dc, bias_, dy, dcr);
      MaskPositive(dy, L.y.data(), n);
      dx = dy;
      continue;
    }
    const float* gate = soft ? L.s.data() : L.g.data();
    if (!differentiable_gate_) {
      // ∂y = 1[y > 0] ⊙ ∂a ⊙ g (∂a is not needed afterwards).
      LinearTangent(rows, h.out, h.in, xw, ctx, x, dx, theta + h.std_weight, param(h.std_weight),
                    param(h.std_bias), act.context, dc, bias_, dy, dcr);
      kernels::MaskMultiply(dy, L.y.data(), gate, n, dy);
      dx = dy;
      continue;
    }
    float* da = Grow(T.da, n);
    LinearTangent(rows, h.out, h.in, xw, ctx, x, dx, theta + h.std_weight, param(h.std_weight),
                  param(h.std_bias), act.context, dc, bias_, da, dcr);
    {
      float* dh = Grow(T.dh, rows * h.nm);
      LinearTangent(rows, h.nm, h.in, xw, ctx, x, dx, theta + h.in_nm_weight, param(h.in_nm_weight),
                    param(h.in_nm_bias), act.context, dc, bias_, dh, dcr);
      MaskPositive(dh, L.h.data(), rows * h.nm);
      float* ds = Grow(T.ds, n);
      LinearTangent(rows, h.out, h.nm, h.nm, 0, L.h.data(), dh, theta + h.out_nm_weight,
                    param(h.out_nm_weight), param(h.out_nm_bias), nullptr, nullptr, bias_, ds);
      const float* sv = L.s.data();
      for (int64_t i = 0; i < n; ++i) ds[i] *= 1.0f - sv[i] * sv[i];
      kernels::MaskMultiplyAdd(da, gate, L.a.data(), ds, L.y.data(), n, dy);
    }
    dx = dy;
  }
  const int64_t last = layout_.hidden().back().out, out_dim = layout_.out_dim();
  float* out = Grow(tan.out, rows * out_dim);
  LinearTangent(rows, out_dim, last, last, 0, act.layers.back().y.data(), dx,
                theta + layout_.output_weight(), param(layout_.output_weight()),
                param(layout_.output_bias()), nullptr, nullptr, bias_, out);
}

void MlpEngine::TangentBackward(const float* theta, const MlpActivations& act,
                                const MlpTangents& tan, const float* dd_out, const float* d_theta,
                                const float* d_context, float* dgrad_theta, float* dgrad_context,
                                const float* d_context_rows, float* dgrad_context_rows) {
  NEUROMOD_CHECK(act.has_deltas, "engine: TangentBackward needs Backward on the chunk first");
  const MlpSpec& s = layout_.spec();
  const bool soft = s.gate == nn::NMGate::kSoft;
  const int64_t rows = act.rows, out_dim = layout_.out_dim();
  const size_t depth = layout_.hidden().size();
  const int64_t last = layout_.hidden().back().out;
  const float* d_out = act.d_out.data();
  // ∂δy_L = ∂δo W_o + δo ∂W_o.
  float* tdy = Grow(tangent_y_, rows * last);
  Mm(false, false, rows, last, out_dim, dd_out, out_dim, theta + layout_.output_weight(), last,
     0.0f, tdy, last);
  if (d_theta != nullptr) {
    Mm(false, false, rows, last, out_dim, d_out, out_dim, d_theta + layout_.output_weight(), last,
       1.0f, tdy, last);
  }
  if (dgrad_theta != nullptr) {
    float* gw = dgrad_theta + layout_.output_weight();
    Mm(true, false, out_dim, last, rows, dd_out, out_dim, act.layers.back().y.data(), last, 1.0f,
       gw, last);
    Mm(true, false, out_dim, last, rows, d_out, out_dim, tan.layers.back().dy.data(), last, 1.0f,
       gw, last);
    ColumnSums(dd_out, rows, out_dim, dgrad_theta + layout_.output_bias(), true);
  }
  for (size_t l = depth; l-- > 0;) {
    const HiddenLayerLayout& h = layout_.hidden()[l];
    const MlpActivations::Layer& L = act.layers[l];
    const MlpTangents::Layer& T = tan.layers[l];
    const float* x = Input(act, l);
    const float* dx = l > 0 ? tan.layers[l - 1].dy.data() : nullptr;
    const int64_t xw = InputWidth(l), n = rows * h.out;
    const int64_t ctx = l == 0 ? s.context_dim : 0;
    const float* da = L.delta.data();  // δa
    const float* q = nullptr;          // δq
    const float* tq = nullptr;         // ∂δq
    if (!s.neuromodulated()) {
      MaskPositive(tdy, L.y.data(), n);  // ∂δa = ∂δz
    } else {
      const float* gate = soft ? L.s.data() : L.g.data();
      if (!differentiable_gate_) {
        kernels::MaskMultiply(tdy, L.y.data(), gate, n, tdy);  // ∂δa = ∂δz ⊙ g
      } else {
        MaskPositive(tdy, L.y.data(), n);  // ∂δz
        const float* dz = L.delta_z.data();
        // δu = δz ⊙ a ⊙ (1 − s²); ∂δu = (∂δz ⊙ a + δz ⊙ ∂a)(1 − s²) − 2 δz ⊙ a ⊙ s ⊙ ∂s.
        float* du = Grow(nm_delta_u_, n);
        float* tdu = Grow(tangent_scratch2_, n);
        for (int64_t i = 0; i < n; ++i) {
          const auto k = static_cast<size_t>(i);
          const float sv = L.s[k], one_minus = 1.0f - sv * sv;
          const float dg = dz[i] * L.a[k];
          const float tdg = tdy[i] * L.a[k] + dz[i] * T.da[k];
          du[i] = dg * one_minus;
          tdu[i] = tdg * one_minus - 2.0f * dg * sv * T.ds[k];
        }
        const int64_t m = rows * h.nm;
        float* dqv = Grow(nm_delta_q_, 2 * m);
        float* tqv = dqv + m;
        Mm(false, false, rows, h.nm, h.out, du, h.out, theta + h.out_nm_weight, h.nm, 0.0f, dqv,
           h.nm);
        Mm(false, false, rows, h.nm, h.out, tdu, h.out, theta + h.out_nm_weight, h.nm, 0.0f, tqv,
           h.nm);
        if (d_theta != nullptr) {
          Mm(false, false, rows, h.nm, h.out, du, h.out, d_theta + h.out_nm_weight, h.nm, 1.0f, tqv,
             h.nm);
        }
        MaskPositive(dqv, L.h.data(), m);
        MaskPositive(tqv, L.h.data(), m);
        q = dqv;
        tq = tqv;
        if (dgrad_theta != nullptr) {
          float* gwm = dgrad_theta + h.out_nm_weight;
          Mm(true, false, h.out, h.nm, rows, tdu, h.out, L.h.data(), h.nm, 1.0f, gwm, h.nm);
          Mm(true, false, h.out, h.nm, rows, du, h.out, T.dh.data(), h.nm, 1.0f, gwm, h.nm);
          ColumnSums(tdu, rows, h.out, dgrad_theta + h.out_nm_bias, true);
          float* gwg = dgrad_theta + h.in_nm_weight;
          Mm(true, false, h.nm, xw, rows, tq, h.nm, x, xw, 1.0f, gwg, h.in);
          if (dx != nullptr) Mm(true, false, h.nm, xw, rows, q, h.nm, dx, xw, 1.0f, gwg, h.in);
          ColumnSums(tq, rows, h.nm, dgrad_theta + h.in_nm_bias, true);
        }
        // ∂δa = ∂δz ⊙ g + δz ⊙ ∂s.
        kernels::MultiplyAdd(tdy, gate, dz, T.ds.data(), n, tdy);
      }
    }
    const float* tda = tdy;
    if (dgrad_theta != nullptr) {
      float* gw = dgrad_theta + h.std_weight;
      Mm(true, false, h.out, xw, rows, tda, h.out, x, xw, 1.0f, gw, h.in);
      if (dx != nullptr) Mm(true, false, h.out, xw, rows, da, h.out, dx, xw, 1.0f, gw, h.in);
      ColumnSums(tda, rows, h.out, dgrad_theta + h.std_bias, true);
    }
    if (ctx > 0 &&
        (dgrad_theta != nullptr || dgrad_context != nullptr || dgrad_context_rows != nullptr)) {
      const float* c = act.context;
      const int64_t units = h.out + (q != nullptr ? h.nm : 0);
      float* sums = Grow(column_sums_, 2 * units);  // Σδ, then Σ∂δ
      ColumnSums(da, rows, h.out, sums, false);
      ColumnSums(tda, rows, h.out, sums + units, false);
      if (q != nullptr) {
        ColumnSums(q, rows, h.nm, sums + h.out, false);
        ColumnSums(tq, rows, h.nm, sums + units + h.out, false);
      }
      if (dgrad_context != nullptr) {
        for (int64_t k = 0; k < ctx; ++k) dgrad_context[k] = 0.0f;
      }
      auto context_part = [&](int64_t w_offset, int64_t first, int64_t count) {
        const float* w = theta + w_offset;
        const float* dw = d_theta != nullptr ? d_theta + w_offset : nullptr;
        float* gw = dgrad_theta != nullptr ? dgrad_theta + w_offset : nullptr;
        for (int64_t j = 0; j < count; ++j) {
          const float sum = sums[first + j], tsum = sums[units + first + j];
          for (int64_t k = 0; k < ctx; ++k) {
            const int64_t idx = j * h.in + xw + k;
            if (gw != nullptr) {
              gw[idx] += tsum * c[k] + (d_context != nullptr ? sum * d_context[k] : 0.0f);
            }
            if (dgrad_context != nullptr) {
              dgrad_context[k] += w[idx] * tsum + (dw != nullptr ? dw[idx] * sum : 0.0f);
            }
          }
        }
      };
      context_part(h.std_weight, 0, h.out);
      if (q != nullptr) context_part(h.in_nm_weight, h.out, h.nm);
      // Per-row context directions and per-row context-gradient tangents.
      auto rows_part = [&](int64_t w_offset, int64_t units_here, const float* delta,
                           const float* tdelta, bool first) {
        const float* w = theta + w_offset + xw;
        const float* dw = d_theta != nullptr ? d_theta + w_offset + xw : nullptr;
        if (dgrad_theta != nullptr && d_context_rows != nullptr) {
          Mm(true, false, units_here, ctx, rows, delta, units_here, d_context_rows, ctx, 1.0f,
             dgrad_theta + w_offset + xw, h.in);
        }
        if (dgrad_context_rows != nullptr) {
          Mm(false, false, rows, ctx, units_here, tdelta, units_here, w, h.in, first ? 0.0f : 1.0f,
             dgrad_context_rows, ctx);
          if (dw != nullptr) {
            Mm(false, false, rows, ctx, units_here, delta, units_here, dw, h.in, 1.0f,
               dgrad_context_rows, ctx);
          }
        }
      };
      rows_part(h.std_weight, h.out, da, tda, true);
      if (q != nullptr) rows_part(h.in_nm_weight, h.nm, q, tq, false);
    } else if (l == 0 && dgrad_context != nullptr) {
      for (int64_t k = 0; k < ctx; ++k) dgrad_context[k] = 0.0f;
    }
    if (l == 0 && ctx == 0 && dgrad_context_rows != nullptr) {
      NEUROMOD_CHECK(false, "engine: per-row context gradients without a context");
    }
    if (l > 0) {
      // ∂δx = ∂δa W_s + δa ∂W_s (+ ∂δq W_g + δq ∂W_g).
      float* next = Grow(tangent_y_next_, rows * xw);
      Mm(false, false, rows, xw, h.out, tda, h.out, theta + h.std_weight, h.in, 0.0f, next, xw);
      if (d_theta != nullptr) {
        Mm(false, false, rows, xw, h.out, da, h.out, d_theta + h.std_weight, h.in, 1.0f, next, xw);
      }
      if (q != nullptr) {
        Mm(false, false, rows, xw, h.nm, tq, h.nm, theta + h.in_nm_weight, h.in, 1.0f, next, xw);
        if (d_theta != nullptr) {
          Mm(false, false, rows, xw, h.nm, q, h.nm, d_theta + h.in_nm_weight, h.in, 1.0f, next, xw);
        }
      }
      std::swap(tangent_y_, tangent_y_next_);
      tdy = tangent_y_.data();
    }
  }
}

}  // namespace neuromod::metarl
