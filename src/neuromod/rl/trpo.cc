#include "neuromod/rl/trpo.h"

#include <chrono>
#include <cmath>
#include <vector>

#include "neuromod/core/error.h"
#include "neuromod/core/timing.h"
#include "neuromod/rl/conjugate_gradient.h"

namespace neuromod::rl {
ShsProduct ParseShsProduct(const std::string& name) {
  if (name == "cg") return ShsProduct::kFromConjugateGradient;
  if (name == "product") return ShsProduct::kExtraProduct;
  throw ConfigError("trpo shs: value '" + name + "' is not allowed; expected one of cg, product");
}

std::string ShsProductName(ShsProduct mode) {
  return mode == ShsProduct::kFromConjugateGradient ? "cg" : "product";
}

TrpoStepResult TrpoStep(TrpoObjective& objective, std::span<float> theta,
                        const TrpoOptions& options) {
  const auto n = static_cast<size_t>(objective.num_parameters());
  NEUROMOD_CHECK(theta.size() == n, "TrpoStep: theta has ", theta.size(), " values, expected ", n);
  TrpoStepResult result;
  std::vector<float> gradient(n), direction(n), hs(n);
  auto start = std::chrono::steady_clock::now();
  result.old_loss = objective.LossAndGradient(gradient);
  result.gradient_seconds = SecondsSince(start);

  start = std::chrono::steady_clock::now();
  const auto damping = static_cast<float>(options.cg_damping);
  const LinearOperator damped_hessian = [&](std::span<const float> v, std::span<float> out) {
    objective.KlHessianVectorProduct(v, out);
    for (size_t i = 0; i < n; ++i) out[i] += damping * v[i];
  };
  const bool from_cg = options.shs == ShsProduct::kFromConjugateGradient;
  const auto cg = ConjugateGradient(
      damped_hessian, gradient, direction,
      {.iterations = options.cg_iterations, .residual_tolerance = options.cg_residual_tolerance},
      from_cg ? std::span<float>(hs) : std::span<float>());
  result.cg_iterations = cg.iterations;
  result.hessian_products = cg.iterations;
  if (!from_cg) {
    damped_hessian(direction, hs);
    ++result.hessian_products;
  }
  result.shs = 0.5 * Dot(direction, hs);
  result.cg_seconds = SecondsSince(start);

  result.new_loss = result.old_loss;
  if (!(result.shs > 0.0) || !std::isfinite(result.shs)) return result;
  const auto lagrange = static_cast<float>(std::sqrt(result.shs / options.max_kl));
  start = std::chrono::steady_clock::now();
  const std::vector<float> old_theta(theta.begin(), theta.end());
  double step_size = 1.0;
  for (int t = 0; t < options.line_search_steps; ++t) {
    ++result.line_search_tries;
    const auto alpha = static_cast<float>(step_size);
    for (size_t i = 0; i < n; ++i) theta[i] = old_theta[i] - alpha * (direction[i] / lagrange);
    const TrpoEvaluation e = objective.Evaluate(theta);
    if (e.loss - result.old_loss < 0.0 && e.kl < options.max_kl) {
      result.accepted = true;
      result.step_size = step_size;
      result.new_loss = e.loss;
      result.kl = e.kl;
      break;
    }
    step_size *= options.backtrack_ratio;
  }
  if (!result.accepted) std::copy(old_theta.begin(), old_theta.end(), theta.begin());
  result.line_search_seconds = SecondsSince(start);
  return result;
}

}  // namespace neuromod::rl
