#include "neuromod/nn/small_matmul.h"

#include "neuromod/nn/small_matmul_variants.h"

namespace neuromod::nn::small_matmul {

namespace {
// Chosen once: the AVX2 + FMA build where the CPU has both (both builds give the same bits).
bool Avx2Fma() {
#if defined(__GNUC__) && defined(__x86_64__)
  static const bool supported = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return supported;
#else
  return false;
#endif
}
// The AVX-512 forward where the CPU has AVX-512 F + DQ (and the FMA the other kernels need).
bool Avx512() {
#if defined(__GNUC__) && defined(__x86_64__)
  static const bool supported = [] {
    __builtin_cpu_init();
    return Avx2Fma() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
  }();
  return supported;
#else
  return false;
#endif
}
}  // namespace

void Forward(const float* x, int64_t m, int64_t in, const float* w, int64_t out, const float* bias,
             float* y) {
  if (Avx512()) return avx512::Forward(x, m, in, w, out, bias, y);
  Avx2Fma() ? avx2::Forward(x, m, in, w, out, bias, y)
            : baseline::Forward(x, m, in, w, out, bias, y);
}

void InputGradient(const float* dy, int64_t m, int64_t out, const float* w, int64_t in,
                   bool accumulate, float* dx) {
  Avx2Fma() ? avx2::InputGradient(dy, m, out, w, in, accumulate, dx)
            : baseline::InputGradient(dy, m, out, w, in, accumulate, dx);
}

void WeightGradient(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,
                    bool accumulate, float* dw) {
  Avx2Fma() ? avx2::WeightGradient(dy, x, m, out, in, accumulate, dw)
            : baseline::WeightGradient(dy, x, m, out, in, accumulate, dw);
}

void CombinedMaskedWeight(float c_t, const float* own, const float* previous, const float* c, int t,
                          const float* w, int64_t n, kernels::MaskFunction f, float* w_eff) {
  Avx2Fma() ? avx2::CombinedMaskedWeight(c_t, own, previous, c, t, w, n, f, w_eff)
            : baseline::CombinedMaskedWeight(c_t, own, previous, c, t, w, n, f, w_eff);
}

void MaskedWeightGradient(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,
                          const float* w, float c_t, float* own_grad, const float* own,
                          const float* previous, int t, double* dots, float* lanes) {
  Avx2Fma() ? avx2::MaskedWeightGradient(dy, x, m, out, in, w, c_t, own_grad, own, previous, t,
                                         dots, lanes)
            : baseline::MaskedWeightGradient(dy, x, m, out, in, w, c_t, own_grad, own, previous, t,
                                             dots, lanes);
}

void ForwardColumns(const float* x, int64_t m, int64_t in, const float* w, int64_t out,
                    const float* bias, float* y, int64_t o_begin, int64_t o_end) {
  if (Avx512()) return avx512::ForwardColumns(x, m, in, w, out, bias, y, o_begin, o_end);
  Avx2Fma() ? avx2::ForwardColumns(x, m, in, w, out, bias, y, o_begin, o_end)
            : baseline::ForwardColumns(x, m, in, w, out, bias, y, o_begin, o_end);
}

void InputGradientColumns(const float* dy, int64_t m, int64_t out, const float* w, int64_t in,
                          bool accumulate, float* dx, int64_t i_begin, int64_t i_end) {
  Avx2Fma() ? avx2::InputGradientColumns(dy, m, out, w, in, accumulate, dx, i_begin, i_end)
            : baseline::InputGradientColumns(dy, m, out, w, in, accumulate, dx, i_begin, i_end);
}

void WeightGradientRows(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,
                        bool accumulate, float* dw, int64_t o_begin, int64_t o_end) {
  Avx2Fma() ? avx2::WeightGradientRows(dy, x, m, out, in, accumulate, dw, o_begin, o_end)
            : baseline::WeightGradientRows(dy, x, m, out, in, accumulate, dw, o_begin, o_end);
}

void CombinedMaskedWeightPart(float c_t, const float* own, const float* previous, const float* c,
                              int t, const float* w, int64_t n, kernels::MaskFunction f,
                              float* w_eff, int64_t e_begin, int64_t e_end) {
  Avx2Fma()
      ? avx2::CombinedMaskedWeightPart(c_t, own, previous, c, t, w, n, f, w_eff, e_begin, e_end)
      : baseline::CombinedMaskedWeightPart(c_t, own, previous, c, t, w, n, f, w_eff, e_begin,
                                           e_end);
}

void MaskedWeightGradientRows(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,
                              const float* w, float c_t, float* own_grad, const float* own,
                              const float* previous, int t, int64_t o_begin, int64_t o_end,
                              float* row_sums, float* row_tails, float* d_row) {
  Avx2Fma() ? avx2::MaskedWeightGradientRows(dy, x, m, out, in, w, c_t, own_grad, own, previous, t,
                                             o_begin, o_end, row_sums, row_tails, d_row)
            : baseline::MaskedWeightGradientRows(dy, x, m, out, in, w, c_t, own_grad, own, previous,
                                                 t, o_begin, o_end, row_sums, row_tails, d_row);
}

void ReduceMaskedDots(const float* row_sums, const float* row_tails, const float* own,
                      const float* previous, int64_t out, int64_t in, int t, int j_begin, int j_end,
                      double* dots) {
  Avx2Fma()
      ? avx2::ReduceMaskedDots(row_sums, row_tails, own, previous, out, in, t, j_begin, j_end, dots)
      : baseline::ReduceMaskedDots(row_sums, row_tails, own, previous, out, in, t, j_begin, j_end,
                                   dots);
}

}  // namespace neuromod::nn::small_matmul
