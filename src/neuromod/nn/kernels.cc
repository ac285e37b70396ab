#include "neuromod/nn/kernels.h"

#include <algorithm>
#include <cmath>
#if defined(NEUROMOD_HAVE_MVEC)
#include <immintrin.h>
#endif

// AVX-512 and AVX2 clones next to the baseline one, dispatched once at load time (glibc ifunc).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define NEUROMOD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define NEUROMOD_CLONES
#endif

namespace neuromod::nn::kernels {

// The loops are written branch-free (products with 0/1) so that they vectorise: score signs are
// random, and a branch would mispredict half the time.
NEUROMOD_CLONES void MaskedProduct(const float* scores, const float* weight, int64_t n,
                                   MaskFunction f, float* out) {
  switch (f) {
    case MaskFunction::kBinary:
      for (int64_t e = 0; e < n; ++e) out[e] = weight[e] * static_cast<float>(scores[e] >= 0.0f);
      break;
    case MaskFunction::kBinaryStrict:
      for (int64_t e = 0; e < n; ++e) out[e] = weight[e] * static_cast<float>(scores[e] > 0.0f);
      break;
    case MaskFunction::kContinuous:
      for (int64_t e = 0; e < n; ++e) {
        const float s = scores[e];
        out[e] = weight[e] * (s > 0.0f ? s : 0.0f);
      }
      break;
  }
}

NEUROMOD_CLONES void Scale(float c, const float* x, int64_t n, float* out) {
  for (int64_t e = 0; e < n; ++e) out[e] = c * x[e];
}

NEUROMOD_CLONES void ReluInPlace(float* y, int64_t n) {
  for (int64_t e = 0; e < n; ++e) y[e] = y[e] > 0.0f ? y[e] : 0.0f;
}

NEUROMOD_CLONES void ReluBackwardInPlace(const float* y, float* dz, int64_t n) {
  for (int64_t e = 0; e < n; ++e) dz[e] *= static_cast<float>(y[e] > 0.0f);
}

#if defined(NEUROMOD_HAVE_MVEC)
// libmvec's SSE-ABI variant (an ifunc: glibc picks the implementation for the CPU at load time).
extern "C" __m128 _ZGVbN4v_tanhf(__m128);
void TanhInPlace(float* x, int64_t n) {
  int64_t e = 0;
  for (; e + 4 <= n; e += 4) _mm_storeu_ps(x + e, _ZGVbN4v_tanhf(_mm_loadu_ps(x + e)));
  if (e < n) {  // the tail through the same function, so a value's result does not depend on n
    alignas(16) float tail[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    std::copy(x + e, x + n, tail);
    _mm_store_ps(tail, _ZGVbN4v_tanhf(_mm_load_ps(tail)));
    std::copy(tail, tail + (n - e), x + e);
  }
}
#else
void TanhInPlace(float* x, int64_t n) {
  for (int64_t e = 0; e < n; ++e) x[e] = std::tanh(x[e]);
}
#endif

NEUROMOD_CLONES void StraightThroughAccumulate(float* g, const float* w, float c, float* grad,
                                               int64_t n) {
  if (c == 1.0f) {
    for (int64_t e = 0; e < n; ++e) {
      g[e] *= w[e];
      grad[e] += g[e];
    }
    return;
  }
  for (int64_t e = 0; e < n; ++e) {
    g[e] *= w[e];
    grad[e] += c * g[e];
  }
}

NEUROMOD_CLONES double SumOfSquares(const float* x, int64_t n) {
  float partial[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int64_t e = 0;
  for (; e + 8 <= n; e += 8) {
    for (int k = 0; k < 8; ++k) partial[k] += x[e + k] * x[e + k];
  }
  double sum = 0.0;
  for (; e < n; ++e) sum += static_cast<double>(x[e]) * x[e];
  for (float p : partial) sum += p;
  return sum;
}

NEUROMOD_CLONES void AddColumnSums(const float* x, int64_t rows, int64_t cols, float* out) {
  for (int64_t r = 0; r < rows; ++r) {
    const float* row = x + r * cols;
    for (int64_t c = 0; c < cols; ++c) out[c] += row[c];
  }
}

NEUROMOD_CLONES void AccumulateScaledSquares(const float* g, float scale, float* out, int64_t n) {
  for (int64_t e = 0; e < n; ++e) out[e] += scale * (g[e] * g[e]);
}

NEUROMOD_CLONES double QuadraticPenalty(const float* theta, const float* anchor,
                                        const float* fisher, float grad_scale, float* grad,
                                        int64_t n) {
  float partial[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int64_t e = 0;
  for (; e + 8 <= n; e += 8) {
    for (int k = 0; k < 8; ++k) {
      const float d = theta[e + k] - anchor[e + k];
      const float w = fisher[e + k] * d;
      grad[e + k] += grad_scale * w;
      partial[k] += w * d;
    }
  }
  double sum = 0.0;
  for (; e < n; ++e) {
    const float d = theta[e] - anchor[e];
    const float w = fisher[e] * d;
    grad[e] += grad_scale * w;
    sum += static_cast<double>(w) * d;
  }
  for (float p : partial) sum += p;
  return sum;
}

NEUROMOD_CLONES void RmspropStep(const float* g, float alpha, float eps, float lr, float* v,
                                 float* theta, int64_t n) {
  const float one_minus_alpha = 1.0f - alpha;
  for (int64_t e = 0; e < n; ++e) {
    v[e] = v[e] * alpha + one_minus_alpha * g[e] * g[e];
    theta[e] -= lr * (g[e] / (std::sqrt(v[e]) + eps));
  }
}

}  // namespace neuromod::nn::kernels
