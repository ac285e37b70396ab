#include "neuromod/nn/blas.h"

extern "C" {
// The CBLAS ABI: enum arguments are ints (CblasRowMajor = 101, CblasNoTrans = 111,
// CblasTrans = 112).
void cblas_sgemm(int order, int trans_a, int trans_b, int m, int n, int k, float alpha,
                 const float* a, int lda, const float* b, int ldb, float beta, float* c, int ldc);
void cblas_sgemv(int order, int trans, int m, int n, float alpha, const float* a, int lda,
                 const float* x, int incx, float beta, float* y, int incy);
float cblas_sdot(int n, const float* x, int incx, const float* y, int incy);
}

namespace neuromod::nn::blas {

namespace {
constexpr int kRowMajor = 101;
int Trans(bool t) { return t ? 112 : 111; }
}  // namespace

void Gemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, float alpha, const float* a,
          int64_t lda, const float* b, int64_t ldb, float beta, float* c, int64_t ldc) {
  cblas_sgemm(kRowMajor, Trans(trans_a), Trans(trans_b), static_cast<int>(m), static_cast<int>(n),
              static_cast<int>(k), alpha, a, static_cast<int>(lda), b, static_cast<int>(ldb), beta,
              c, static_cast<int>(ldc));
}

void Gemv(bool trans, int64_t rows, int64_t cols, float alpha, const float* a, const float* x,
          float beta, float* y) {
  cblas_sgemv(kRowMajor, Trans(trans), static_cast<int>(rows), static_cast<int>(cols), alpha, a,
              static_cast<int>(cols), x, 1, beta, y, 1);
}

float Dot(int64_t n, const float* x, const float* y) {
  return cblas_sdot(static_cast<int>(n), x, 1, y, 1);
}

}  // namespace neuromod::nn::blas
