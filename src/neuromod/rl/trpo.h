// One Trust Region Policy Optimization step (Schulman et al. 2015) over a flat parameter vector,
// as cavia's `MetaLearner.step` takes it for the meta-update (thesis §4.5.1, Table 4.2;
// lmzintgraf/cavia 91f093a `rl/metalearner.py`, unchanged in dlpbc/nm-metarl e90252a):
//
//   g = ∇L(θ_old);  s = CG(H + δI, g) with H the Hessian of the KL at θ_old (10 iterations,
//   δ = 1e-5);  shs = ½ sᵀ(H + δI)s;  λ = sqrt(shs / max_kl);  step = s / λ;
//   line search θ = θ_old − α·step, α = 1, 0.8, 0.8², … (15 tries), accepting the first α with
//   L(θ) − L(θ_old) < 0 and KL(θ ‖ θ_old) < max_kl; if none is accepted θ_old is restored.
//
// The objective is an interface so that the meta-learners (CAVIA, MAML, and Half-Cheetah's users)
// supply the loss, the Hessian-vector product and the evaluations however they compute them.
// shs's (H + δI)s is, by default, accumulated from the conjugate gradient's own products
// (conjugate_gradient.h: s = Σ v_j p_j, so (H + δI)s = Σ v_j (H + δI)p_j), equal to the reference's
// extra product after the loop up to rounding and one Hessian product (of 11) cheaper;
// `ShsProduct::kExtraProduct` takes the reference's product (docs/fidelity.md).
// One guard the reference lacks: a non-positive or non-finite shs (e.g. a zero gradient) leaves
// θ_old unchanged instead of dividing by zero.
#ifndef NEUROMOD_RL_TRPO_H_
#define NEUROMOD_RL_TRPO_H_

#include <cstdint>
#include <span>
#include <string>

namespace neuromod::rl {

// Where shs's (H + δI)s comes from (see above).
enum class ShsProduct { kFromConjugateGradient, kExtraProduct };
ShsProduct ParseShsProduct(const std::string& name);  // "cg" | "product"
std::string ShsProductName(ShsProduct mode);

struct TrpoOptions {
  double max_kl = 1e-2;
  int cg_iterations = 10;
  double cg_damping = 1e-5;
  double cg_residual_tolerance = 1e-10;
  int line_search_steps = 15;
  double backtrack_ratio = 0.8;
  ShsProduct shs = ShsProduct::kFromConjugateGradient;
};

struct TrpoEvaluation {
  double loss = 0.0;
  double kl = 0.0;
};

class TrpoObjective {
 public:
  virtual ~TrpoObjective() = default;
  virtual int64_t num_parameters() const = 0;
  // At the parameters the step starts from (θ_old): the surrogate loss, its gradient written to
  // `gradient`.
  virtual double LossAndGradient(std::span<float> gradient) = 0;
  // out = H v, the Hessian of KL(π_θ ‖ π_old) at θ_old (no damping; TrpoStep adds it).
  virtual void KlHessianVectorProduct(std::span<const float> v, std::span<float> out) = 0;
  // Surrogate loss and KL against the old policy, at parameters `theta`.
  virtual TrpoEvaluation Evaluate(std::span<const float> theta) = 0;
};

struct TrpoStepResult {
  double old_loss = 0.0;
  double new_loss = 0.0;   // loss of the parameters kept (old_loss if none was accepted)
  double kl = 0.0;         // KL of the parameters kept (0 if none was accepted)
  double step_size = 0.0;  // accepted α (0 if none)
  int line_search_tries = 0;
  bool accepted = false;
  int cg_iterations = 0;
  double shs = 0.0;
  // Wall seconds per phase.
  double gradient_seconds = 0.0;
  int hessian_products = 0;  // cg_iterations, + 1 with ShsProduct::kExtraProduct
  double cg_seconds = 0.0;   // conjugate gradient and the shs product (all Hessian products)
  double line_search_seconds = 0.0;
};

// Updates `theta` (θ_old on entry) in place.
TrpoStepResult TrpoStep(TrpoObjective& objective, std::span<float> theta,
                        const TrpoOptions& options);

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_TRPO_H_
