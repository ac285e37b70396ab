// Element-wise helpers shared by the two halves of the MLP engine (mlp_engine.cc: forward and
// backward; mlp_engine_tangent.cc: forward-mode tangents). Internal to systems/metarl.
#ifndef NEUROMOD_SYSTEMS_METARL_ENGINE_MLP_ENGINE_INTERNAL_H_
#define NEUROMOD_SYSTEMS_METARL_ENGINE_MLP_ENGINE_INTERNAL_H_

#include <cstdint>
#include <vector>

#include "neuromod/nn/blas.h"
#include "neuromod/nn/kernels.h"
#include "neuromod/systems/metarl/engine/engine_kernels.h"

namespace neuromod::metarl::engine_internal {

// While a recorder is active (one thread), every engine GEMM appends its shape: the benchmark
// replays them on bare BLAS as the matrix-multiply floor of an iteration.
struct GemmShape {
  bool trans_a = false, trans_b = false;
  int64_t m = 0, n = 0, k = 0;
};
struct GemmShapeRecorder {
  std::vector<GemmShape> shapes;
  static inline thread_local GemmShapeRecorder* active = nullptr;
};

inline float* Grow(std::vector<float>& v, int64_t n) {
  if (static_cast<int64_t>(v.size()) < n) v.resize(static_cast<size_t>(n));
  return v.data();
}

// C[m×n] (row length ldc) = op(A)·op(B) + beta·C.
inline void Mm(bool ta, bool tb, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda,
               const float* b, int64_t ldb, float beta, float* c, int64_t ldc) {
  if (GemmShapeRecorder* r = GemmShapeRecorder::active) r->shapes.push_back({ta, tb, m, n, k});
  nn::blas::Gemm(ta, tb, m, n, k, 1.0f, a, lda, b, ldb, beta, c, ldc);
}

// y[r, j] += bias[j].
inline void AddRowBias(float* y, int64_t rows, int64_t cols, const float* bias) {
  kernels::AddRowBias(y, rows, cols, bias);
}

// y[r, j] = bias[j].
inline void SetRowBias(float* y, int64_t rows, int64_t cols, const float* bias) {
  for (int64_t r = 0; r < rows; ++r) {
    float* row = y + r * cols;
    for (int64_t j = 0; j < cols; ++j) row[j] = bias[j];
  }
}

// out[j] (+)= Σ_r x[r, j].
inline void ColumnSums(const float* x, int64_t rows, int64_t cols, float* out, bool accumulate) {
  kernels::ColumnSums(x, rows, cols, out, accumulate);
}

// x ← x ⊙ 1[mask > 0].
inline void MaskPositive(float* x, const float* mask, int64_t n) {
  nn::kernels::ReluBackwardInPlace(mask, x, n);
}

}  // namespace neuromod::metarl::engine_internal

#endif  // NEUROMOD_SYSTEMS_METARL_ENGINE_MLP_ENGINE_INTERNAL_H_
