#include "neuromod/systems/penna/conv_autoencoder_step.h"

#include <algorithm>
#include <cmath>

#include "neuromod/nn/blas.h"

namespace neuromod::systems::penna {
namespace {

// A stride-2, unpadded layer between a `big` × `big` and a `small` × `small` grid: a convolution
// reads big and writes small, a transposed convolution reads small and writes big. Big position
// = 2 · small position + kernel offset in both.
struct Layer {
  int cin, cout, big, small, k;
  bool transposed;
  int in_side() const { return transposed ? small : big; }
  int out_side() const { return transposed ? big : small; }
  // Per image: input and output activations, and the column buffer.
  int64_t in_size() const { return int64_t{cin} * in_side() * in_side(); }
  int64_t out_size() const { return int64_t{cout} * out_side() * out_side(); }
  int64_t columns() const { return int64_t{transposed ? cout : cin} * k * k * small * small; }
  int64_t weight_size() const { return int64_t{cin} * cout * k * k; }
};

constexpr Layer kLayers[8] = {
    {3, 16, 32, 15, 3, false}, {16, 32, 15, 7, 3, false}, {32, 32, 7, 3, 3, false},
    {32, 8, 3, 1, 3, false},   {8, 32, 3, 1, 3, true},    {32, 32, 7, 3, 3, true},
    {32, 16, 15, 7, 3, true},  {16, 3, 32, 15, 4, true},
};

// col[(c·k + i)·k + j][image · small² + p·small + q] = grid[c][image][(2p + i)·big + 2q + j].
void Im2Col(const float* grid, int channels, int n, int big, int small, int k, float* col) {
  const int64_t cols = int64_t{n} * small * small;
  for (int c = 0; c < channels; ++c) {
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k; ++j) {
        float* row = col + ((int64_t{c} * k + i) * k + j) * cols;
        for (int image = 0; image < n; ++image) {
          const float* g = grid + (int64_t{c} * n + image) * big * big + i * big + j;
          for (int p = 0; p < small; ++p) {
            for (int q = 0; q < small; ++q) *row++ = g[2 * p * big + 2 * q];
          }
        }
      }
    }
  }
}

// The adjoint of Im2Col: grid = 0, then every column entry added to its grid position.
void Col2Im(const float* col, int channels, int n, int big, int small, int k, float* grid) {
  std::fill_n(grid, int64_t{channels} * n * big * big, 0.0f);
  const int64_t cols = int64_t{n} * small * small;
  for (int c = 0; c < channels; ++c) {
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k; ++j) {
        const float* row = col + ((int64_t{c} * k + i) * k + j) * cols;
        for (int image = 0; image < n; ++image) {
          float* g = grid + (int64_t{c} * n + image) * big * big + i * big + j;
          for (int p = 0; p < small; ++p) {
            for (int q = 0; q < small; ++q) g[2 * p * big + 2 * q] += *row++;
          }
        }
      }
    }
  }
}

// Offsets of the activations a_0 (input) .. a_8 (reconstruction) for n images.
std::array<int64_t, 10> ActivationOffsets(int n) {
  std::array<int64_t, 10> at{};
  at[1] = kLayers[0].in_size() * n;
  for (int l = 0; l < 8; ++l) at[l + 2] = at[l + 1] + kLayers[l].out_size() * n;
  return at;
}
}  // namespace

int64_t ConvAutoencoderStep::ParameterSize(int i) {
  const Layer& l = kLayers[i / 2];
  return i % 2 == 0 ? l.weight_size() : l.cout;
}

void ConvAutoencoderStep::Reserve(int images) {
  if (images <= capacity_) return;
  capacity_ = images;
  int64_t columns = 0, grads = 0;
  for (const Layer& l : kLayers) {
    columns = std::max(columns, l.columns());
    grads = std::max({grads, l.in_size(), l.out_size()});
  }
  activations_.resize(static_cast<size_t>(ActivationOffsets(images)[9]));
  columns_.resize(static_cast<size_t>(columns * images));
  grad_a_.resize(static_cast<size_t>(grads * images));
  grad_b_.resize(static_cast<size_t>(grads * images));
}

void ConvAutoencoderStep::Forward(const std::array<const float*, kParameters>& params,
                                  const float* x, int n, int last_layer) {
  Reserve(n);
  const auto at = ActivationOffsets(n);
  float* a = activations_.data();
  // Image-major [image][c][pixel] → channel-major [c][image][pixel].
  for (int image = 0; image < n; ++image) {
    for (int c = 0; c < 3; ++c) {
      std::copy_n(x + (int64_t{image} * 3 + c) * 1024, 1024, a + (int64_t{c} * n + image) * 1024);
    }
  }
  float* col = columns_.data();
  for (int li = 0; li <= last_layer; ++li) {
    const Layer& l = kLayers[li];
    const float* w = params[static_cast<size_t>(2 * li)];
    const float* bias = params[static_cast<size_t>(2 * li + 1)];
    const float* in = a + at[static_cast<size_t>(li)];
    float* out = a + at[static_cast<size_t>(li + 1)];
    const int64_t positions = int64_t{n} * l.small * l.small;
    if (!l.transposed) {
      const int64_t depth = int64_t{l.cin} * l.k * l.k;
      Im2Col(in, l.cin, n, l.big, l.small, l.k, col);
      nn::blas::Gemm(false, false, l.cout, positions, depth, 1.0f, w, depth, col, positions, 0.0f,
                     out, positions);
    } else {
      const int64_t depth = int64_t{l.cout} * l.k * l.k;
      nn::blas::Gemm(true, false, depth, positions, l.cin, 1.0f, w, depth, in, positions, 0.0f, col,
                     positions);
      Col2Im(col, l.cout, n, l.big, l.small, l.k, out);
    }
    const int64_t plane = int64_t{n} * l.out_side() * l.out_side();
    for (int c = 0; c < l.cout; ++c) {
      float* y = out + c * plane;
      const float b = bias[c];
      if (li < 7) {
        for (int64_t e = 0; e < plane; ++e) y[e] = std::max(y[e] + b, 0.0f);
      } else {
        for (int64_t e = 0; e < plane; ++e) y[e] = 1.0f / (1.0f + std::exp(-(y[e] + b)));
      }
    }
  }
}

void ConvAutoencoderStep::Encode(const std::array<const float*, kParameters>& params,
                                 const float* x, int n, float* latents) {
  Forward(params, x, n, 3);
  const float* z = activations_.data() + ActivationOffsets(n)[4];  // [8][n]
  for (int image = 0; image < n; ++image) {
    for (int c = 0; c < 8; ++c) latents[image * 8 + c] = z[int64_t{c} * n + image];
  }
}

double ConvAutoencoderStep::Gradient(const std::array<const float*, kParameters>& params,
                                     const float* x, const float* weights, int n,
                                     const std::array<float*, kParameters>& grads) {
  Forward(params, x, n, 7);
  const auto at = ActivationOffsets(n);
  const float* a = activations_.data();
  const float* target = a;  // a_0: the input, channel-major
  const float* y = a + at[8];
  float* g = grad_a_.data();
  float* next = grad_b_.data();
  // Loss and ∂L/∂z of the sigmoid's input, as PyTorch's binary_cross_entropy(_backward) and
  // sigmoid_backward compute them.
  double loss = 0.0;
  for (int c = 0; c < 3; ++c) {
    for (int image = 0; image < n; ++image) {
      const int64_t base = (int64_t{c} * n + image) * 1024;
      const float w = weights[image];
      // Two loops so the gradient's vectorises (the log calls keep the loss's scalar).
      for (int e = 0; e < 1024; ++e) {
        const float yv = y[base + e], t = target[base + e];
        const float s = (1.0f - yv) * yv;
        g[base + e] = w * (yv - t) / std::max(s, 1e-12f) * s;
      }
      double sum = 0.0;
      for (int e = 0; e < 1024; ++e) {
        const float yv = y[base + e], t = target[base + e];
        sum +=
            (t - 1.0f) * std::max(std::log1p(-yv), -100.0f) - t * std::max(std::log(yv), -100.0f);
      }
      loss += static_cast<double>(w) * sum;
    }
  }
  float* col = columns_.data();
  for (int li = 7; li >= 0; --li) {
    const Layer& l = kLayers[li];
    const float* w = params[static_cast<size_t>(2 * li)];
    float* dw = grads[static_cast<size_t>(2 * li)];
    float* db = grads[static_cast<size_t>(2 * li + 1)];
    const float* in = a + at[static_cast<size_t>(li)];
    const int64_t plane = int64_t{n} * l.out_side() * l.out_side();
    for (int c = 0; c < l.cout; ++c) {
      double sum = 0.0;
      for (int64_t e = 0; e < plane; ++e) sum += g[c * plane + e];
      db[c] = static_cast<float>(sum);
    }
    const int64_t positions = int64_t{n} * l.small * l.small;
    if (!l.transposed) {
      const int64_t depth = int64_t{l.cin} * l.k * l.k;
      Im2Col(in, l.cin, n, l.big, l.small, l.k, col);
      nn::blas::Gemm(false, true, l.cout, depth, positions, 1.0f, g, positions, col, positions,
                     0.0f, dw, depth);
      if (li == 0) break;
      nn::blas::Gemm(true, false, depth, positions, l.cout, 1.0f, w, depth, g, positions, 0.0f, col,
                     positions);
      Col2Im(col, l.cin, n, l.big, l.small, l.k, next);
    } else {
      const int64_t depth = int64_t{l.cout} * l.k * l.k;
      Im2Col(g, l.cout, n, l.big, l.small, l.k, col);
      nn::blas::Gemm(false, true, l.cin, depth, positions, 1.0f, in, positions, col, positions,
                     0.0f, dw, depth);
      nn::blas::Gemm(false, false, l.cin, positions, depth, 1.0f, w, depth, col, positions, 0.0f,
                     next, positions);
    }
    // Through the ReLU that produced this layer's input: gradient only where it was positive.
    const int64_t in_total = l.in_size() * n;
    for (int64_t e = 0; e < in_total; ++e) next[e] = in[e] > 0.0f ? next[e] : 0.0f;
    std::swap(g, next);
  }
  return loss;
}

void RmspropUpdate(float* theta, float* square_avg, const float* grad, int64_t n, double lr,
                   double alpha, double eps) {
  // The scalars as LibTorch passes them to its float kernels (1 − α computed in double).
  const auto a = static_cast<float>(alpha), one_minus_alpha = static_cast<float>(1.0 - alpha);
  const auto rate = static_cast<float>(lr), epsilon = static_cast<float>(eps);
  for (int64_t e = 0; e < n; ++e) {
    const float g = grad[e];
    const float s = square_avg[e] * a + one_minus_alpha * g * g;
    square_avg[e] = s;
    theta[e] -= rate * (g / (std::sqrt(s) + epsilon));
  }
}

}  // namespace neuromod::systems::penna
