// Linear decoding of a quantity from features, scored out of sample.
//
// Used to read what PEARL's encoder inferred (thesis §4.3.3, Fig. 4.3a; issue "PEARL proven"):
// how well the goal of each test task can be read off the posterior mean q(z|c) by a linear map.
// An in-sample R² of a fit with p features over n tasks is inflated (a random feature set scores
// about p / (n − 1)); the leave-one-out (PRESS) R² is not: each task's residual is that of the
// fit to the other n − 1 tasks, e_i / (1 − h_ii) with h the hat matrix X(XᵀX)⁻¹Xᵀ, and
//   R²_loo = 1 − Σ_i (e_i / (1 − h_ii))² / Σ_i (y_i − ȳ)².
// It is 1 for a perfect linear decoder, about 0 for features unrelated to y, and can be negative.
#ifndef NEUROMOD_METRICS_REGRESSION_H_
#define NEUROMOD_METRICS_REGRESSION_H_

#include <vector>

namespace neuromod::metrics {

// Leave-one-out R² of the least-squares fit y ≈ b₀ + Σ_j b_j x_j (an intercept is added).
// `x` is [sample][feature]. Returns NaN when it is undefined: fewer than features + 3 samples,
// y constant, XᵀX singular (a feature constant or collinear) or a sample with leverage 1.
// Throws UsageError when the rows' lengths differ or y has another length.
double LeaveOneOutR2(const std::vector<std::vector<double>>& x, const std::vector<double>& y);

}  // namespace neuromod::metrics

#endif  // NEUROMOD_METRICS_REGRESSION_H_
