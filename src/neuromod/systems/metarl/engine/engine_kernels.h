// The element-wise loops of the meta-RL engine (mlp_engine.h), branch-free and compiled for AVX2
// as well as the x86-64 baseline (picked at load time, like nn/kernels.h, whose ReLU loops the
// engine uses too). Every variant performs the same IEEE operations per element (no FMA
// contraction), so results do not depend on the variant. Pointers must not alias unless stated ("in
// place").
#ifndef NEUROMOD_SYSTEMS_METARL_ENGINE_ENGINE_KERNELS_H_
#define NEUROMOD_SYSTEMS_METARL_ENGINE_ENGINE_KERNELS_H_

#include <cstdint>

namespace neuromod::metarl::kernels {

// out = x ⊙ 1[mask > 0] (ReLU backward through an output `mask`).
void MaskPositive(const float* x, const float* mask, int64_t n, float* out);
// out = (x ⊙ 1[mask > 0]) ⊙ g (out may be x).
void MaskMultiply(const float* x, const float* mask, const float* g, int64_t n, float* out);
// out = (a ⊙ b + c ⊙ d) ⊙ 1[mask > 0] (out may be a or c).
void MaskMultiplyAdd(const float* a, const float* b, const float* c, const float* d,
                     const float* mask, int64_t n, float* out);
// out = x ⊙ y (out may be x).
void Multiply(const float* x, const float* y, int64_t n, float* out);
// out = a ⊙ b + c ⊙ d (out may be a or c).
void MultiplyAdd(const float* a, const float* b, const float* c, const float* d, int64_t n,
                 float* out);
// y = ReLU(a ⊙ g) (y may be a).
void ReluProduct(const float* a, const float* g, int64_t n, float* y);
// g = −1 where u < 0, else 1 (the hard gate; g may be u).
void HardGate(const float* u, int64_t n, float* g);
// y[r, :] += bias for rows × cols.
void AddRowBias(float* y, int64_t rows, int64_t cols, const float* bias);
// out (+)= column sums of x [rows, cols].
void ColumnSums(const float* x, int64_t rows, int64_t cols, float* out, bool accumulate);

}  // namespace neuromod::metarl::kernels

#endif  // NEUROMOD_SYSTEMS_METARL_ENGINE_ENGINE_KERNELS_H_
