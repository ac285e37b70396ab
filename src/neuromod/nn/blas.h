// Row-major single-precision BLAS calls used by the hand-differentiated masked layers
// (fused_masked_mlp.h). They go to the system BLAS LibTorch also links (OpenBLAS via Debian's
// `libblas.so.3` alternative), declared here so no BLAS development header is needed.
#ifndef NEUROMOD_NN_BLAS_H_
#define NEUROMOD_NN_BLAS_H_

#include <cstdint>

namespace neuromod::nn::blas {

// C[m×n] = alpha · op(A) · op(B) + beta · C, op(X) = Xᵀ when `trans_x`; leading dimensions are
// the row lengths of A, B and C as stored.
void Gemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, float alpha, const float* a,
          int64_t lda, const float* b, int64_t ldb, float beta, float* c, int64_t ldc);
// y = alpha · op(A) · x + beta · y for A stored [rows × cols] (op(A) = Aᵀ when `trans`).
void Gemv(bool trans, int64_t rows, int64_t cols, float alpha, const float* a, const float* x,
          float beta, float* y);
// Σ x_i y_i.
float Dot(int64_t n, const float* x, const float* y);

}  // namespace neuromod::nn::blas

#endif  // NEUROMOD_NN_BLAS_H_
