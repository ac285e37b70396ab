#include "neuromod/systems/metarl/engine/mlp_engine.h"

#include <cmath>
#include <cstring>

#include "neuromod/core/error.h"
#include "neuromod/nn/kernels.h"
#include "neuromod/systems/metarl/engine/mlp_engine_internal.h"

namespace neuromod::metarl {

using engine_internal::ColumnSums;
using engine_internal::Grow;
using engine_internal::MaskPositive;
using engine_internal::Mm;

MlpEngine::MlpEngine(const MlpLayout& layout)
    : layout_(layout),
      differentiable_gate_(
          layout.spec().neuromodulated() &&
          nn::GateIsDifferentiable(layout.spec().gate, layout.spec().hard_gradient)) {}

void MlpEngine::EnsureLayers(MlpActivations& act) const {
  act.layers.resize(layout_.hidden().size());
}

void MlpEngine::EnsureLayers(MlpTangents& tan) const { tan.layers.resize(layout_.hidden().size()); }

const float* MlpEngine::Input(const MlpActivations& act, size_t l) const {
  return l == 0 ? act.obs : act.layers[l - 1].y.data();
}

int64_t MlpEngine::InputWidth(size_t l) const {
  return l == 0 ? layout_.spec().obs_dim : layout_.hidden()[l - 1].out;
}

namespace {

// Sets rows [group_end[i−1], group_end[i]) of y [rows, out] to bias + W_c·context_i, where W_c
// are the context columns of a weight with row length `in` (context columns after the obs_dim
// observation columns); without a context every row gets the bias. The layer's GEMM then
// accumulates onto it (beta = 1), which saves BLAS's zero fill and a pass over the output.
void SetGroupBias(float* y, int64_t out, const float* weight, int64_t in, int64_t obs_dim,
                  int64_t context_dim, const float* bias, const float* contexts,
                  const std::vector<int64_t>& group_end, std::vector<float>& scratch) {
  float* b = Grow(scratch, out);
  int64_t begin = 0;
  for (size_t g = 0; g < group_end.size(); ++g) {
    const float* c = context_dim > 0 ? contexts + static_cast<int64_t>(g) * context_dim : nullptr;
    for (int64_t j = 0; j < out; ++j) {
      float v = bias[j];
      for (int64_t k = 0; k < context_dim; ++k) v += weight[j * in + obs_dim + k] * c[k];
      b[j] = v;
    }
    engine_internal::SetRowBias(y + begin * out, group_end[g] - begin, out, b);
    begin = group_end[g];
  }
}

}  // namespace

void MlpEngine::Forward(const float* theta, const float* context, const float* obs, int64_t rows,
                        MlpActivations& act) {
  ForwardGroups(theta, context, {rows}, obs, rows, act);
  act.context = context;
}

void MlpEngine::ForwardGroups(const float* theta, const float* contexts,
                              const std::vector<int64_t>& group_end, const float* obs, int64_t rows,
                              MlpActivations& act) {
  const MlpSpec& s = layout_.spec();
  NEUROMOD_CHECK(!group_end.empty() && group_end.back() == rows, "engine: row groups must end at ",
                 rows);
  NEUROMOD_CHECK(s.context_dim == 0 || contexts != nullptr, "engine: the network needs a context");
  EnsureLayers(act);
  act.rows = rows;
  act.obs = obs;
  act.context = group_end.size() == 1 ? contexts : nullptr;
  act.has_deltas = false;
  const bool soft = s.gate == nn::NMGate::kSoft;
  for (size_t l = 0; l < layout_.hidden().size(); ++l) {
    const HiddenLayerLayout& h = layout_.hidden()[l];
    MlpActivations::Layer& L = act.layers[l];
    const float* x = Input(act, l);
    const int64_t xw = InputWidth(l), n = rows * h.out;
    const int64_t ctx = l == 0 ? s.context_dim : 0;
    const float* w = theta + h.std_weight;
    if (!s.neuromodulated()) {
      float* y = Grow(L.y, n);
      SetGroupBias(y, h.out, w, h.in, xw, ctx, theta + h.std_bias, contexts, group_end, bias_);
      Mm(false, true, rows, h.out, xw, x, xw, w, h.in, 1.0f, y, h.out);
      nn::kernels::ReluInPlace(y, n);
      continue;
    }
    float* a = differentiable_gate_ ? Grow(L.a, n) : Grow(L.y, n);
    SetGroupBias(a, h.out, w, h.in, xw, ctx, theta + h.std_bias, contexts, group_end, bias_);
    Mm(false, true, rows, h.out, xw, x, xw, w, h.in, 1.0f, a, h.out);
    float* m = Grow(L.h, rows * h.nm);
    const float* wg = theta + h.in_nm_weight;
    SetGroupBias(m, h.nm, wg, h.in, xw, ctx, theta + h.in_nm_bias, contexts, group_end, bias_);
    Mm(false, true, rows, h.nm, xw, x, xw, wg, h.in, 1.0f, m, h.nm);
    nn::kernels::ReluInPlace(m, rows * h.nm);
    float* u = differentiable_gate_ ? Grow(L.s, n) : Grow(L.g, n);
    engine_internal::SetRowBias(u, rows, h.out, theta + h.out_nm_bias);
    Mm(false, true, rows, h.out, h.nm, m, h.nm, theta + h.out_nm_weight, h.nm, 1.0f, u, h.out);
    const float* gate = u;
    if (differentiable_gate_) {
      for (int64_t i = 0; i < n; ++i) u[i] = std::tanh(u[i]);
      if (!soft) {
        float* g = Grow(L.g, n);
        kernels::HardGate(u, n, g);  // sign(tanh u) with sign(0) = 1, as nn::HardGateValue
        gate = g;
      }
    } else {
      kernels::HardGate(u, n, u);
    }
    float* y = Grow(L.y, n);  // may alias `a` (hard gate, zero gradient)
    kernels::ReluProduct(a, gate, n, y);
  }
  const int64_t last = layout_.hidden().back().out, out_dim = layout_.out_dim();
  float* out = Grow(act.out, rows * out_dim);
  engine_internal::SetRowBias(out, rows, out_dim, theta + layout_.output_bias());
  Mm(false, true, rows, out_dim, last, act.layers.back().y.data(), last,
     theta + layout_.output_weight(), last, 1.0f, out, out_dim);
}

void MlpEngine::Backward(const float* theta, MlpActivations& act, const float* d_out,
                         float* grad_theta, float* grad_context, bool keep_deltas,
                         float* grad_context_rows) {
  const MlpSpec& s = layout_.spec();
  const int64_t rows = act.rows, out_dim = layout_.out_dim();
  const bool soft = s.gate == nn::NMGate::kSoft;
  if (keep_deltas) {
    float* kept = Grow(act.d_out, rows * out_dim);
    if (kept != d_out) {
      std::memcpy(kept, d_out, sizeof(float) * static_cast<size_t>(rows * out_dim));
    }
  }
  act.has_deltas = false;
  const size_t depth = layout_.hidden().size();
  const int64_t last = layout_.hidden().back().out;
  float* dy = Grow(delta_y_, rows * last);
  Mm(false, false, rows, last, out_dim, d_out, out_dim, theta + layout_.output_weight(), last, 0.0f,
     dy, last);
  if (grad_theta != nullptr) {
    Mm(true, false, out_dim, last, rows, d_out, out_dim, act.layers.back().y.data(), last, 1.0f,
       grad_theta + layout_.output_weight(), last);
    ColumnSums(d_out, rows, out_dim, grad_theta + layout_.output_bias(), true);
  }
  for (size_t l = depth; l-- > 0;) {
    const HiddenLayerLayout& h = layout_.hidden()[l];
    MlpActivations::Layer& L = act.layers[l];
    const float* x = Input(act, l);
    const int64_t xw = InputWidth(l), n = rows * h.out;
    const int64_t ctx = l == 0 ? s.context_dim : 0;
    const bool need_input = l > 0;
    const bool need_context = l == 0 && ctx > 0 && grad_context != nullptr;
    // δa (kept in act, or in place of δy), and δz for differentiable gates.
    float* da = keep_deltas ? Grow(L.delta, n) : dy;
    const float* dz = nullptr;
    const float* dq = nullptr;
    if (!s.neuromodulated()) {
      if (da == dy) {
        nn::kernels::ReluBackwardInPlace(L.y.data(), dy, n);
      } else {
        kernels::MaskPositive(dy, L.y.data(), n, da);
      }
    } else {
      const float* gate = soft ? L.s.data() : L.g.data();
      if (differentiable_gate_) {
        float* z = keep_deltas ? Grow(L.delta_z, n) : Grow(nm_scratch_, n);
        kernels::MaskPositive(dy, L.y.data(), n, z);
        kernels::Multiply(z, gate, n, da);
        dz = z;
      } else {
        kernels::MaskMultiply(dy, L.y.data(), gate, n, da);
      }
      if (differentiable_gate_) {
        float* du = Grow(nm_delta_u_, n);
        const float* sv = L.s.data();
        const float* av = L.a.data();
        for (int64_t i = 0; i < n; ++i) du[i] = dz[i] * av[i] * (1.0f - sv[i] * sv[i]);
        float* q = Grow(nm_delta_q_, rows * h.nm);
        Mm(false, false, rows, h.nm, h.out, du, h.out, theta + h.out_nm_weight, h.nm, 0.0f, q,
           h.nm);
        MaskPositive(q, L.h.data(), rows * h.nm);
        dq = q;
        if (grad_theta != nullptr) {
          Mm(true, false, h.out, h.nm, rows, du, h.out, L.h.data(), h.nm, 1.0f,
             grad_theta + h.out_nm_weight, h.nm);
          ColumnSums(du, rows, h.out, grad_theta + h.out_nm_bias, true);
          Mm(true, false, h.nm, xw, rows, q, h.nm, x, xw, 1.0f, grad_theta + h.in_nm_weight, h.in);
          ColumnSums(q, rows, h.nm, grad_theta + h.in_nm_bias, true);
        }
      }
    }
    if (grad_theta != nullptr) {
      Mm(true, false, h.out, xw, rows, da, h.out, x, xw, 1.0f, grad_theta + h.std_weight, h.in);
      ColumnSums(da, rows, h.out, grad_theta + h.std_bias, true);
    }
    if (ctx > 0 && (grad_theta != nullptr || need_context)) {
      // The context columns: ∂W_c = (Σ_r δa_r) cᵀ, ∂c = W_cᵀ Σ_r δa_r (and the same through W_g).
      const int64_t width = h.out + (dq != nullptr ? h.nm : 0);
      float* sums = Grow(column_sums_, width);
      ColumnSums(da, rows, h.out, sums, false);
      if (dq != nullptr) ColumnSums(dq, rows, h.nm, sums + h.out, false);
      if (need_context) {
        for (int64_t k = 0; k < ctx; ++k) grad_context[k] = 0.0f;
      }
      auto context_part = [&](const float* w, float* gw, const float* col, int64_t units) {
        for (int64_t j = 0; j < units; ++j) {
          for (int64_t k = 0; k < ctx; ++k) {
            if (gw != nullptr) gw[j * h.in + xw + k] += col[j] * act.context[k];
            if (need_context) grad_context[k] += w[j * h.in + xw + k] * col[j];
          }
        }
      };
      context_part(theta + h.std_weight,
                   grad_theta != nullptr ? grad_theta + h.std_weight : nullptr, sums, h.out);
      if (dq != nullptr) {
        context_part(theta + h.in_nm_weight,
                     grad_theta != nullptr ? grad_theta + h.in_nm_weight : nullptr, sums + h.out,
                     h.nm);
      }
    } else if (need_context) {
      for (int64_t k = 0; k < ctx; ++k) grad_context[k] = 0.0f;
    }
    if (l == 0 && grad_context_rows != nullptr) {
      NEUROMOD_CHECK(ctx > 0, "engine: per-row context gradients without a context");
      // Row r's ∂c = W_cᵀ δa_r (+ W_g,cᵀ δq_r): the context columns of the layer-1 weights.
      Mm(false, false, rows, ctx, h.out, da, h.out, theta + h.std_weight + xw, h.in, 0.0f,
         grad_context_rows, ctx);
      if (dq != nullptr) {
        Mm(false, false, rows, ctx, h.nm, dq, h.nm, theta + h.in_nm_weight + xw, h.in, 1.0f,
           grad_context_rows, ctx);
      }
    }
    if (need_input) {
      float* next = Grow(delta_y_next_, rows * xw);
      Mm(false, false, rows, xw, h.out, da, h.out, theta + h.std_weight, h.in, 0.0f, next, xw);
      if (dq != nullptr) {
        Mm(false, false, rows, xw, h.nm, dq, h.nm, theta + h.in_nm_weight, h.in, 1.0f, next, xw);
      }
      std::swap(delta_y_, delta_y_next_);
      dy = delta_y_.data();
    }
  }
  act.has_deltas = keep_deltas;
}

int64_t MlpEngine::ForwardMultiplyAdds(int64_t rows) const {
  int64_t macs = 0;
  for (size_t l = 0; l < layout_.hidden().size(); ++l) {
    const HiddenLayerLayout& h = layout_.hidden()[l];
    const int64_t xw = InputWidth(l);
    macs += rows * xw * h.out;
    if (h.nm > 0) macs += rows * xw * h.nm + rows * h.nm * h.out;
  }
  return macs + rows * layout_.hidden().back().out * layout_.out_dim();
}

}  // namespace neuromod::metarl
