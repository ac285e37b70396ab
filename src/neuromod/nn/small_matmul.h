// Matrix products of a linear layer y = x·Wᵀ for the few-row batches of the reference PPO (thesis
// §5.4, Table 5.14: minibatches of 8, rollouts of 4 workers), where a general BLAS spends most of
// its time packing the weight matrix for a product it then uses once. These read W in place.
//
// Every row of the result is computed on its own (eight-lane partial sums along the contraction,
// combined in a fixed order), so a row's value does not depend on how many rows the batch has,
// and the AVX2, baseline and AVX-512 (forward only) builds give the same bits. The masked-layer
// passes fold the LC/BLC score combination (S_eff = c_t·S_t + Σ_{j<t} c_j·P_j) and the
// straight-through gradient (∂L/∂S_t += c_t·(∂L/∂W_eff ⊙ W), g_j = <∂L/∂W_eff ⊙ W, P_j>) into
// one pass over the layer's elements each (see nn/fused_masked_mlp.h for the maths).
#ifndef NEUROMOD_NN_SMALL_MATMUL_H_
#define NEUROMOD_NN_SMALL_MATMUL_H_

#include <cstdint>

#include "neuromod/nn/kernels.h"

namespace neuromod::nn::small_matmul {

// Batches up to this many rows take these kernels; larger ones go to BLAS (nn/blas.h).
inline constexpr int64_t kMaxRows = 32;

// y[m, out] = x[m, in]·Wᵀ (+ bias[out] when not null), W [out, in] row-major.
void Forward(const float* x, int64_t m, int64_t in, const float* w, int64_t out, const float* bias,
             float* y);
// dx[m, in] = dy[m, out]·W, or dx += dy·W when `accumulate`.
void InputGradient(const float* dy, int64_t m, int64_t out, const float* w, int64_t in,
                   bool accumulate, float* dx);
// dW[out, in] = dyᵀ·x, or dW += dyᵀ·x when `accumulate` (rows added in order).
void WeightGradient(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,
                    bool accumulate, float* dw);

// W_eff = W ⊙ g(c_t·own + Σ_{j<t} c[j]·previous[j]) over n elements; previous is [t, n]
// row-major, c has t entries (t = 0: g(c_t·own)).
void CombinedMaskedWeight(float c_t, const float* own, const float* previous, const float* c, int t,
                          const float* w, int64_t n, kernels::MaskFunction f, float* w_eff);

// The weight gradient of a masked layer, never stored: with G = dyᵀ·x [out, in] and d = G ⊙ W,
// adds c_t·d to own_grad and, when `dots` is not null, writes dots[j] = <d, previous[j]> for
// j < t and dots[t] = <d, own>. `lanes` is scratch of 8·(t + 1) + in floats (only with dots).
void MaskedWeightGradient(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,
                          const float* w, float c_t, float* own_grad, const float* own,
                          const float* previous, int t, double* dots, float* lanes);

// Parts of the products above for a team of threads (core/spin_team.h): each gives the same bits
// as the whole call for the part it writes, so any partition reproduces the whole.
// Columns [o_begin, o_end) of Forward's y.
void ForwardColumns(const float* x, int64_t m, int64_t in, const float* w, int64_t out,
                    const float* bias, float* y, int64_t o_begin, int64_t o_end);
// Columns [i_begin, i_end) of InputGradient's dx; i_begin a multiple of 8.
void InputGradientColumns(const float* dy, int64_t m, int64_t out, const float* w, int64_t in,
                          bool accumulate, float* dx, int64_t i_begin, int64_t i_end);
// Rows [o_begin, o_end) of WeightGradient's dW.
void WeightGradientRows(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,
                        bool accumulate, float* dw, int64_t o_begin, int64_t o_end);
// Elements [e_begin, e_end) of CombinedMaskedWeight (n is the full size, the stride of previous).
void CombinedMaskedWeightPart(float c_t, const float* own, const float* previous, const float* c,
                              int t, const float* w, int64_t n, kernels::MaskFunction f,
                              float* w_eff, int64_t e_begin, int64_t e_end);
// Rows [o_begin, o_end) of MaskedWeightGradient: own_grad as there; instead of the dots, each
// row's eight-lane partial dots go to row_sums[(o·(t + 1) + j)·8, +8) and its in % 8 tail of d to
// row_tails[o·(in % 8), +in % 8). d_row: scratch of `in` floats per thread. ReduceMaskedDots then
// writes dots[j] for j in [j_begin, j_end) exactly as MaskedWeightGradient does (rows in order).
// row_sums == nullptr: own_grad only (MaskedWeightGradient without dots).
void MaskedWeightGradientRows(const float* dy, const float* x, int64_t m, int64_t out, int64_t in,
                              const float* w, float c_t, float* own_grad, const float* own,
                              const float* previous, int t, int64_t o_begin, int64_t o_end,
                              float* row_sums, float* row_tails, float* d_row);
void ReduceMaskedDots(const float* row_sums, const float* row_tails, const float* own,
                      const float* previous, int64_t out, int64_t in, int t, int j_begin, int j_end,
                      double* dots);

}  // namespace neuromod::nn::small_matmul

#endif  // NEUROMOD_NN_SMALL_MATMUL_H_
