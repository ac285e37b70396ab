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
}  // namespace

void Forward(const float* x, int64_t m, int64_t in, const float* w, int64_t out, const float* bias,
             float* y) {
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

}  // namespace neuromod::nn::small_matmul
