#include "neuromod/systems/metarl/engine/engine_kernels.h"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define NEUROMOD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define NEUROMOD_CLONES
#endif

namespace neuromod::metarl::kernels {

NEUROMOD_CLONES void MaskPositive(const float* __restrict x, const float* __restrict mask,
                                  int64_t n, float* __restrict out) {
  for (int64_t i = 0; i < n; ++i) out[i] = mask[i] > 0.0f ? x[i] : 0.0f;
}

NEUROMOD_CLONES void MaskMultiply(const float* x, const float* mask, const float* g, int64_t n,
                                  float* out) {
  for (int64_t i = 0; i < n; ++i) out[i] = (mask[i] > 0.0f ? x[i] : 0.0f) * g[i];
}

NEUROMOD_CLONES void MaskMultiplyAdd(const float* a, const float* b, const float* c, const float* d,
                                     const float* mask, int64_t n, float* out) {
  for (int64_t i = 0; i < n; ++i) {
    const float v = a[i] * b[i] + c[i] * d[i];
    out[i] = mask[i] > 0.0f ? v : 0.0f;
  }
}

NEUROMOD_CLONES void Multiply(const float* x, const float* y, int64_t n, float* out) {
  for (int64_t i = 0; i < n; ++i) out[i] = x[i] * y[i];
}

NEUROMOD_CLONES void MultiplyAdd(const float* a, const float* b, const float* c, const float* d,
                                 int64_t n, float* out) {
  for (int64_t i = 0; i < n; ++i) out[i] = a[i] * b[i] + c[i] * d[i];
}

NEUROMOD_CLONES void ReluProduct(const float* a, const float* g, int64_t n, float* y) {
  for (int64_t i = 0; i < n; ++i) {
    const float z = a[i] * g[i];
    y[i] = z > 0.0f ? z : 0.0f;
  }
}

NEUROMOD_CLONES void HardGate(const float* u, int64_t n, float* g) {
  for (int64_t i = 0; i < n; ++i) g[i] = u[i] < 0.0f ? -1.0f : 1.0f;
}

NEUROMOD_CLONES void AddRowBias(float* __restrict y, int64_t rows, int64_t cols,
                                const float* __restrict bias) {
  for (int64_t r = 0; r < rows; ++r) {
    float* __restrict row = y + r * cols;
    for (int64_t j = 0; j < cols; ++j) row[j] += bias[j];
  }
}

NEUROMOD_CLONES void ColumnSums(const float* __restrict x, int64_t rows, int64_t cols,
                                float* __restrict out, bool accumulate) {
  if (!accumulate) {
    for (int64_t j = 0; j < cols; ++j) out[j] = 0.0f;
  }
  for (int64_t r = 0; r < rows; ++r) {
    const float* __restrict row = x + r * cols;
    for (int64_t j = 0; j < cols; ++j) out[j] += row[j];
  }
}

}  // namespace neuromod::metarl::kernels
