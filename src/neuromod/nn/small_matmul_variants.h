// The two builds of nn/small_matmul.h's kernels (AVX2 + FMA, x86-64 baseline) that
// small_matmul.cc picks from at run time; the same signatures as the public functions there.
#ifndef NEUROMOD_NN_SMALL_MATMUL_VARIANTS_H_
#define NEUROMOD_NN_SMALL_MATMUL_VARIANTS_H_

#include <cstdint>

#include "neuromod/nn/kernels.h"

#define NEUROMOD_SMALL_MATMUL_DECLARE(ns)                                                        \
  namespace ns {                                                                                 \
  void Forward(const float* x, int64_t m, int64_t in, const float* w, int64_t out,               \
               const float* bias, float* y);                                                     \
  void InputGradient(const float* dy, int64_t m, int64_t out, const float* w, int64_t in,        \
                     bool accumulate, float* dx);                                                \
  void WeightGradient(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,       \
                      bool accumulate, float* dw);                                               \
  void CombinedMaskedWeight(float c_t, const float* own, const float* previous, const float* c,  \
                            int t, const float* w, int64_t n, kernels::MaskFunction f,           \
                            float* w_eff);                                                       \
  void MaskedWeightGradient(const float* dy, const float* x, int64_t m, int64_t out, int64_t in, \
                            const float* w, float c_t, float* own_grad, const float* own,        \
                            const float* previous, int t, double* dots, float* lanes);           \
  }

namespace neuromod::nn::small_matmul {
NEUROMOD_SMALL_MATMUL_DECLARE(avx2)
NEUROMOD_SMALL_MATMUL_DECLARE(baseline)
}  // namespace neuromod::nn::small_matmul

#undef NEUROMOD_SMALL_MATMUL_DECLARE

#endif  // NEUROMOD_NN_SMALL_MATMUL_VARIANTS_H_
