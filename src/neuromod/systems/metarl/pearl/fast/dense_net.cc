#include "neuromod/systems/metarl/pearl/fast/dense_net.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "neuromod/core/error.h"
#include "neuromod/nn/blas.h"
#include "neuromod/nn/kernels.h"

namespace neuromod::metarl::fast {
namespace dense_net_internal {

using nn::blas::Gemm;

// y [rows, out] = x [rows, in] · Wᵀ + b.
void Linear(const float* x, int64_t rows, int64_t in, int64_t out, const float* w, const float* b,
            std::vector<float>& y) {
  // As torch's addmm for F.linear: the output starts as the bias rows, then += x·Wᵀ.
  y.resize(static_cast<size_t>(rows * out));
  for (int64_t r = 0; r < rows; ++r) std::copy_n(b, out, y.data() + r * out);
  Gemm(false, true, rows, out, in, 1.0f, x, in, w, in, 1.0f, y.data(), out);
}

// grad_w [out, in] += dzᵀ · x; grad_b [out] += Σ_rows dz.
void AddWeightGradients(const float* dz, const float* x, int64_t rows, int64_t in, int64_t out,
                        float* grad_w, float* grad_b) {
  Gemm(true, false, out, in, rows, 1.0f, dz, out, x, in, 1.0f, grad_w, in);
  nn::kernels::AddColumnSums(dz, rows, out, grad_b);
}

// dx [rows, in] (+)= dz [rows, out] · W.
void InputGradient(const float* dz, const float* w, int64_t rows, int64_t in, int64_t out,
                   float beta, float* dx) {
  Gemm(false, false, rows, in, out, 1.0f, dz, out, w, in, beta, dx, in);
}

}  // namespace dense_net_internal

DenseNet::DenseNet(DenseNetSpec spec) : spec_(std::move(spec)) {
  NEUROMOD_CHECK(spec_.input > 0 && !spec_.hidden.empty() && !spec_.heads.empty(),
                 "DenseNet: needs an input, hidden layers and a head");
  int64_t in = spec_.input, offset = 0;
  for (int64_t out : spec_.hidden) {
    LayerOffsets l;
    l.in = in;
    l.out = out;
    l.w = offset;
    l.b = (offset += out * in);
    offset += out;
    if (spec_.nm_size > 0) {
      const int64_t m = spec_.nm_size;
      l.wg = offset;
      l.bg = (offset += m * in);
      l.wm = (offset += m);
      l.bm = (offset += out * m);
      offset += out;
    }
    layers_.push_back(l);
    in = out;
  }
  for (int64_t width : spec_.heads) {
    LayerOffsets h;
    h.in = in;
    h.out = width;
    h.w = offset;
    h.b = (offset += width * in);
    offset += width;
    heads_.push_back(h);
  }
  size_ = offset;
}

void DenseNet::Forward(const float* theta, const float* input, int64_t rows,
                       DenseNetPass& pass) const {
  using dense_net_internal::Linear;
  pass.rows = rows;
  pass.input = input;
  pass.layers.resize(layers_.size());
  pass.heads.resize(heads_.size());
  const float* x = input;
  for (size_t i = 0; i < layers_.size(); ++i) {
    const LayerOffsets& l = layers_[i];
    DenseNetPass::Layer& a = pass.layers[i];
    const auto n = static_cast<size_t>(rows * l.out);
    if (spec_.nm_size == 0) {
      Linear(x, rows, l.in, l.out, theta + l.w, theta + l.b, a.y);
      nn::kernels::ReluInPlace(a.y.data(), static_cast<int64_t>(n));
    } else {
      Linear(x, rows, l.in, l.out, theta + l.w, theta + l.b, a.a);
      Linear(x, rows, l.in, spec_.nm_size, theta + l.wg, theta + l.bg, a.h);
      nn::kernels::ReluInPlace(a.h.data(), static_cast<int64_t>(a.h.size()));
      Linear(a.h.data(), rows, spec_.nm_size, l.out, theta + l.wm, theta + l.bm, a.s);
      a.y.resize(n);
      nn::kernels::TanhInPlace(a.s.data(), static_cast<int64_t>(n));
      for (size_t k = 0; k < n; ++k) {
        const float q = a.a[k] * a.s[k];
        a.y[k] = q > 0.0f ? q : 0.0f;
      }
    }
    x = a.y.data();
  }
  for (size_t k = 0; k < heads_.size(); ++k) {
    const LayerOffsets& h = heads_[k];
    Linear(x, rows, h.in, h.out, theta + h.w, theta + h.b, pass.heads[k]);
  }
}

void DenseNet::Backward(const float* theta, DenseNetPass& pass,
                        const std::vector<const float*>& d_heads, float* grad,
                        float* d_input) const {
  using dense_net_internal::AddWeightGradients;
  using dense_net_internal::InputGradient;
  NEUROMOD_CHECK(d_heads.size() == heads_.size(), "DenseNet::Backward: one gradient per head");
  const int64_t rows = pass.rows;
  const int64_t last = layers_.back().out;
  // ∂L/∂y_L from the heads.
  pass.dy.assign(static_cast<size_t>(rows * last), 0.0f);
  const float* y_last = pass.layers.back().y.data();
  for (size_t k = 0; k < heads_.size(); ++k) {
    if (d_heads[k] == nullptr) continue;
    const LayerOffsets& h = heads_[k];
    if (grad != nullptr) {
      AddWeightGradients(d_heads[k], y_last, rows, h.in, h.out, grad + h.w, grad + h.b);
    }
    InputGradient(d_heads[k], theta + h.w, rows, h.in, h.out, 1.0f, pass.dy.data());
  }
  for (size_t i = layers_.size(); i-- > 0;) {
    const LayerOffsets& l = layers_[i];
    DenseNetPass::Layer& a = pass.layers[i];
    const float* x = i == 0 ? pass.input : pass.layers[i - 1].y.data();
    const auto n = static_cast<size_t>(rows * l.out);
    const bool need_dx = i > 0 || d_input != nullptr;
    float* dx = nullptr;
    if (need_dx) {
      if (i > 0) {
        pass.dy_next.resize(static_cast<size_t>(rows * l.in));
        dx = pass.dy_next.data();
      } else {
        dx = d_input;
      }
    }
    // dq = ∂L/∂(pre-ReLU), in place of dy.
    nn::kernels::ReluBackwardInPlace(a.y.data(), pass.dy.data(), static_cast<int64_t>(n));
    if (spec_.nm_size == 0) {
      if (grad != nullptr) {
        AddWeightGradients(pass.dy.data(), x, rows, l.in, l.out, grad + l.w, grad + l.b);
      }
      if (dx != nullptr) InputGradient(pass.dy.data(), theta + l.w, rows, l.in, l.out, 0.0f, dx);
    } else {
      const int64_t m = spec_.nm_size;
      // q = a ⊙ s: ∂a = dq ⊙ s (kept in dq), ∂u = dq ⊙ a ⊙ (1 − s²) for s = tanh(u).
      pass.dq.resize(n);
      pass.du.resize(n);
      for (size_t k = 0; k < n; ++k) {
        const float d = pass.dy[k], s = a.s[k];
        pass.dq[k] = d * s;
        pass.du[k] = d * a.a[k] * (1.0f - s * s);
      }
      pass.dh.resize(static_cast<size_t>(rows * m));
      if (grad != nullptr) {
        AddWeightGradients(pass.du.data(), a.h.data(), rows, m, l.out, grad + l.wm, grad + l.bm);
      }
      InputGradient(pass.du.data(), theta + l.wm, rows, m, l.out, 0.0f, pass.dh.data());
      nn::kernels::ReluBackwardInPlace(a.h.data(), pass.dh.data(),
                                       static_cast<int64_t>(pass.dh.size()));
      if (grad != nullptr) {
        AddWeightGradients(pass.dq.data(), x, rows, l.in, l.out, grad + l.w, grad + l.b);
        AddWeightGradients(pass.dh.data(), x, rows, l.in, m, grad + l.wg, grad + l.bg);
      }
      if (dx != nullptr) {
        InputGradient(pass.dq.data(), theta + l.w, rows, l.in, l.out, 0.0f, dx);
        InputGradient(pass.dh.data(), theta + l.wg, rows, l.in, m, 1.0f, dx);
      }
    }
    if (i > 0) std::swap(pass.dy, pass.dy_next);
  }
}

}  // namespace neuromod::metarl::fast
