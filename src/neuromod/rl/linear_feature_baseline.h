// The linear feature baseline of Duan et al. 2016 (suppl. 2) as cavia's `baseline.py` implements
// it (lmzintgraf/cavia 91f093a, byte-identical in dlpbc/nm-metarl e90252a; thesis §4.5.1: "both
// the inner and outer loop training employed a linear feature baseline"). Torch-free, on the
// padded time-major batches of meta-RL sampling ([T, B] with a 0/1 mask).
//
// Features of step (t, b), m = mask: o = obs·m, a_l = cumsum_t(m)·m / 100 (a 1-based time index
// over 100), φ = [o, o², a_l, a_l², a_l³, m] (2·obs_dim + 4 values). Targets are the discounted
// returns R_t = r_t·m_t + γ R_{t+1}. The fit solves (FᵀF + λI) c = FᵀR with λ = 1e-5; where the
// solve fails λ grows by 10, up to 5 attempts (as the reference). The prediction is φ·c (no bias).
// Numerics: FᵀF and FᵀR are accumulated and solved (Cholesky) in double; the reference solves in
// float32 with LAPACK's gels.
#ifndef NEUROMOD_RL_LINEAR_FEATURE_BASELINE_H_
#define NEUROMOD_RL_LINEAR_FEATURE_BASELINE_H_

#include <cstdint>
#include <span>
#include <vector>

namespace neuromod::rl {

struct LinearFeatureBaselineOptions {
  double reg_coeff = 1e-5;
  double reg_increment = 10.0;  // added to λ after a failed solve
  int max_attempts = 5;
  double time_scale = 100.0;  // a_l = (t + 1) / time_scale
};

// R_t = r_t·m_t + γ R_{t+1}, R_T = 0, over [T, B] arrays (the reference's `BatchEpisodes.returns`).
void DiscountedReturns(const float* rewards, const float* mask, int64_t steps, int64_t batch,
                       double gamma, float* returns);

class LinearFeatureBaseline {
 public:
  explicit LinearFeatureBaseline(int64_t obs_dim, const LinearFeatureBaselineOptions& options = {});

  int64_t feature_size() const { return 2 * obs_dim_ + 4; }
  // obs [T, B, obs_dim], returns and mask [T, B]. Throws RuntimeFailure if every attempt fails.
  void Fit(const float* obs, const float* returns, const float* mask, int64_t steps, int64_t batch);
  // values [T, B] = φ·c (zero on padding, whose features are zero).
  void Predict(const float* obs, const float* mask, int64_t steps, int64_t batch,
               float* values) const;
  std::span<const double> coefficients() const { return coefficients_; }
  // Features of one step (feature_size() values), exposed for tests.
  void Features(const float* obs_row, float mask, float cumulative_mask, double* out) const;

 private:
  int64_t obs_dim_;
  LinearFeatureBaselineOptions options_;
  std::vector<double> coefficients_;
  std::vector<double> gram_, rhs_, features_;  // reused across fits
};

// Solves A x = b in place for a symmetric positive definite A (n × n, row-major, overwritten by
// its Cholesky factor); returns false if A is not numerically positive definite.
bool CholeskySolve(std::vector<double>& a, std::vector<double>& b, int64_t n);

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_LINEAR_FEATURE_BASELINE_H_
