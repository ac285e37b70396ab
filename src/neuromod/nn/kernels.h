// Element-wise loops of the hand-differentiated networks, the flat RMSprop step and the EWC
// penalty/Fisher (thesis §5.4, §5.5; see nn/fused_mlp.h, rl/flat_rmsprop.h, agents/ewc_agent.h),
// kept in one place so that each is compiled for AVX-512 and AVX2 as well as the x86-64 baseline
// and picked at run time (GCC target clones). Every variant performs the same IEEE operations per
// element (no contraction into FMA: the project builds with -ffp-contract=off) and the reductions
// have a fixed lane structure, so the results do not depend on which variant runs.
#ifndef NEUROMOD_NN_KERNELS_H_
#define NEUROMOD_NN_KERNELS_H_

#include <cstdint>

namespace neuromod::nn::kernels {

// out = weight ⊙ 1[scores ≥ 0] (binary), weight ⊙ 1[scores > 0] (binary, strict) or
// weight ⊙ max(scores, 0) (continuous).
enum class MaskFunction { kBinary, kBinaryStrict, kContinuous };
void MaskedProduct(const float* scores, const float* weight, int64_t n, MaskFunction f, float* out);
// out = c · x.
void Scale(float c, const float* x, int64_t n, float* out);
// y = max(y, 0).
void ReluInPlace(float* y, int64_t n);
// dz ← dz ⊙ 1[y > 0] (the gradient through a ReLU whose output is y).
void ReluBackwardInPlace(const float* y, float* dz, int64_t n);
// x ← tanh(x): glibc's vector tanhf (libmvec, four lanes at a time, ≤ 4 ulp from the correctly
// rounded value) where the build found it, else std::tanh. The same values on one machine.
void TanhInPlace(float* x, int64_t n);
// Straight-through gradient of W_eff = W ⊙ g(S): g ← g ⊙ w (in place), then grad += c · g.
void StraightThroughAccumulate(float* g, const float* w, float c, float* grad, int64_t n);
// Σ x² (eight float partial sums, combined in double).
double SumOfSquares(const float* x, int64_t n);
// out[c] += Σ_r x[r, c] for x [rows, cols] row-major, rows added in order (bias gradients).
void AddColumnSums(const float* x, int64_t rows, int64_t cols, float* out);
// out += scale · g² (the EWC Fisher diagonal of one minibatch).
void AccumulateScaledSquares(const float* g, float scale, float* out, int64_t n);
// The EWC penalty's pieces in one pass: d = θ − θ*, w = F ⊙ d; grad += grad_scale · w; returns
// Σ w ⊙ d (eight float partial sums, combined in double).
double QuadraticPenalty(const float* theta, const float* anchor, const float* fisher,
                        float grad_scale, float* grad, int64_t n);
// RMSprop without momentum: v ← αv + (1−α)g²; θ ← θ − lr·g / (√v + eps).
void RmspropStep(const float* g, float alpha, float eps, float lr, float* v, float* theta,
                 int64_t n);

}  // namespace neuromod::nn::kernels

#endif  // NEUROMOD_NN_KERNELS_H_
