// The builds of nn/small_matmul.h's kernels (AVX2 + FMA, x86-64 baseline, and AVX-512 for the
// forward) that small_matmul.cc picks from at run time; the same signatures as the public
// functions there.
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
  void ForwardColumns(const float* x, int64_t m, int64_t in, const float* w, int64_t out,        \
                      const float* bias, float* y, int64_t o_begin, int64_t o_end);              \
  void InputGradientColumns(const float* dy, int64_t m, int64_t out, const float* w, int64_t in, \
                            bool accumulate, float* dx, int64_t i_begin, int64_t i_end);         \
  void WeightGradientRows(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,   \
                          bool accumulate, float* dw, int64_t o_begin, int64_t o_end);           \
  void CombinedMaskedWeightPart(float c_t, const float* own, const float* previous,              \
                                const float* c, int t, const float* w, int64_t n,                \
                                kernels::MaskFunction f, float* w_eff, int64_t e_begin,          \
                                int64_t e_end);                                                  \
  void MaskedWeightGradientRows(const float* dy, const float* x, int64_t m, int64_t out,         \
                                int64_t in, const float* w, float c_t, float* own_grad,          \
                                const float* own, const float* previous, int t, int64_t o_begin, \
                                int64_t o_end, float* row_sums, float* row_tails, float* d_row); \
  void ReduceMaskedDots(const float* row_sums, const float* row_tails, const float* own,         \
                        const float* previous, int64_t out, int64_t in, int t, int j_begin,      \
                        int j_end, double* dots);                                                \
  }

namespace neuromod::nn::small_matmul {
// AVX-512 (F + DQ + FMA): Forward only, the product that accumulates in registers.
namespace avx512 {
void Forward(const float* x, int64_t m, int64_t in, const float* w, int64_t out, const float* bias,
             float* y);
void ForwardColumns(const float* x, int64_t m, int64_t in, const float* w, int64_t out,
                    const float* bias, float* y, int64_t o_begin, int64_t o_end);
}  // namespace avx512
NEUROMOD_SMALL_MATMUL_DECLARE(avx2)
NEUROMOD_SMALL_MATMUL_DECLARE(baseline)
}  // namespace neuromod::nn::small_matmul

#undef NEUROMOD_SMALL_MATMUL_DECLARE

#endif  // NEUROMOD_NN_SMALL_MATMUL_VARIANTS_H_
