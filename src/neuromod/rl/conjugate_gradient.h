// Conjugate gradient for A x = b with A symmetric positive definite, given only x ↦ A x — TRPO's
// search direction s = H⁻¹ g (thesis §4.5.1, Table 4.2: 10 iterations), as cavia's
// `rl_utils/optimization.py: conjugate_gradient` runs it: x₀ = 0, p = r = b, and after each
// iteration the loop stops once rᵀr < residual_tolerance (1e-10). Vectors are float32 as in the
// reference; the scalars (dot products, step sizes) are accumulated in double. A zero curvature
// pᵀAp (e.g. b = 0) ends the iteration instead of dividing by zero.
//
// A x comes for free: x = Σ_j v_j p_j over the iterations and every A p_j is computed, so
// A x = Σ_j v_j A p_j (equal to a direct product up to rounding). TRPO's shs = ½ sᵀ(H + δI)s
// uses it instead of the extra product the reference takes after the loop.
#ifndef NEUROMOD_RL_CONJUGATE_GRADIENT_H_
#define NEUROMOD_RL_CONJUGATE_GRADIENT_H_

#include <functional>
#include <span>

namespace neuromod::rl {

// out = A v (out has the size of v).
using LinearOperator = std::function<void(std::span<const float> v, std::span<float> out)>;

struct ConjugateGradientOptions {
  int iterations = 10;
  double residual_tolerance = 1e-10;
};

struct ConjugateGradientResult {
  int iterations = 0;           // operator applications
  double residual_squared = 0;  // rᵀr at the end
};

// Writes the solution into x (size of b) and, when `ax` is not empty (size of b), A x accumulated
// from the iterations' products.
ConjugateGradientResult ConjugateGradient(const LinearOperator& a, std::span<const float> b,
                                          std::span<float> x,
                                          const ConjugateGradientOptions& options = {},
                                          std::span<float> ax = {});

// Σ x_i y_i in double.
double Dot(std::span<const float> x, std::span<const float> y);

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_CONJUGATE_GRADIENT_H_
