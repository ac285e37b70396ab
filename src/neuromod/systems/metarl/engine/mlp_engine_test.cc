// The hand-differentiated engine against LibTorch autograd (in double) on the same parameters:
// forward outputs, gradients of Σ c·log π w.r.t. θ and the context, forward-over-reverse
// Hessian–vector products (all parameters and the context jointly), and the KL's Fisher product.
#include "neuromod/systems/metarl/engine/mlp_engine.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "neuromod/nn/libtorch.h"
#include "neuromod/systems/metarl/cavia/policy.h"
#include "neuromod/systems/metarl/engine/policy_head.h"

namespace neuromod::metarl {
namespace {
namespace mlp_engine_test {

struct Case {
  std::string name;
  MlpSpec spec;
};

std::vector<Case> Cases() {
  std::vector<Case> cases;
  for (int nm : {0, 3}) {
    for (HeadKind head : {HeadKind::kCategorical, HeadKind::kGaussian}) {
      for (int gate = 0; gate < (nm > 0 ? 3 : 1); ++gate) {
        MlpSpec s;
        s.obs_dim = 3;
        s.context_dim = 2;
        s.hidden = {6, 5};
        s.nm_size = nm;
        s.head = head;
        s.action_dim = head == HeadKind::kGaussian ? 2 : 4;
        s.gate = gate == 0 ? nn::NMGate::kHard : gate == 1 ? nn::NMGate::kSoft : nn::NMGate::kHard;
        s.hard_gradient =
            gate == 2 ? nn::HardGateGradient::kStraightThrough : nn::HardGateGradient::kZero;
        std::string name =
            (nm > 0 ? "npn-" : "spn-") + std::string(head == HeadKind::kGaussian ? "gauss" : "cat");
        if (nm > 0) name += gate == 0 ? "-hard" : gate == 1 ? "-soft" : "-ste";
        cases.push_back({name, s});
      }
    }
  }
  MlpSpec maml;  // no context, three hidden layers
  maml.obs_dim = 4;
  maml.context_dim = 0;
  maml.hidden = {5, 4, 3};
  maml.nm_size = 2;
  maml.gate = nn::NMGate::kSoft;
  maml.head = HeadKind::kCategorical;
  maml.action_dim = 3;
  cases.push_back({"npn-soft-no-context-3-layers", maml});
  return cases;
}

struct Fixture {
  MlpLayout layout;
  MetaPolicy policy;
  int64_t rows = 9;
  std::vector<float> theta, obs, context, actions, coef, dtheta, dcontext;
  explicit Fixture(const MlpSpec& spec)
      : layout(spec), policy(spec, at::make_generator<at::CPUGeneratorImpl>(5)) {
    auto gen = at::make_generator<at::CPUGeneratorImpl>(11);
    // Non-zero biases and log-std so that every term is exercised.
    torch::Tensor t = policy->FlatParameters() + 0.3 * torch::randn({layout.size()}, gen);
    if (layout.log_std() >= 0) t.narrow(0, layout.log_std(), spec.action_dim).fill_(-0.4);
    theta = Vec(t);
    obs = Vec(torch::randn({rows, spec.obs_dim}, gen));
    context = Vec(torch::randn({std::max<int64_t>(spec.context_dim, 1)}, gen));
    coef = Vec(torch::randn({rows}, gen));
    dtheta = Vec(torch::randn({layout.size()}, gen));
    dcontext = Vec(torch::randn({std::max<int64_t>(spec.context_dim, 1)}, gen));
    if (spec.head == HeadKind::kGaussian) {
      actions = Vec(torch::randn({rows, spec.action_dim}, gen));
    } else {
      actions = Vec(torch::randint(0, spec.action_dim, {rows}, gen).to(torch::kFloat32));
    }
  }
  static std::vector<float> Vec(const torch::Tensor& t) {
    const torch::Tensor c = t.to(torch::kFloat32).contiguous();
    return {c.data_ptr<float>(), c.data_ptr<float>() + c.numel()};
  }
  static torch::Tensor D(const std::vector<float>& v) { return torch::tensor(v, torch::kFloat64); }
  // Σ c·log π with the autograd path, in double.
  torch::Tensor Loss(const torch::Tensor& th, const torch::Tensor& ctx) {
    const auto dist = policy->Forward(D(obs).view({rows, layout.spec().obs_dim}), ctx, th);
    torch::Tensor a = D(actions);
    if (layout.spec().head == HeadKind::kGaussian) {
      a = a.view({rows, layout.spec().action_dim});
    } else {
      a = a.to(torch::kLong);
    }
    return (dist.LogProb(a) * D(coef)).sum();
  }
};

void ExpectClose(const std::vector<float>& got, const torch::Tensor& want, const std::string& what,
                 double rtol = 2e-4) {
  const torch::Tensor w = want.to(torch::kFloat64).reshape({-1}).contiguous();
  ASSERT_EQ(static_cast<int64_t>(got.size()), w.numel()) << what;
  const double scale = std::max(1e-3, w.abs().max().item<double>());
  for (int64_t i = 0; i < w.numel(); ++i) {
    EXPECT_NEAR(got[static_cast<size_t>(i)], w[i].item<double>(), rtol * scale)
        << what << " entry " << i;
  }
}

TEST(MlpEngine, MatchesAutogradForwardGradientAndHessianVectorProducts) {
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    Fixture f(c.spec);
    const bool has_ctx = c.spec.context_dim > 0;
    MlpEngine engine(f.layout);
    PolicyHead head(f.layout);
    MlpActivations act;
    engine.Forward(f.theta.data(), has_ctx ? f.context.data() : nullptr, f.obs.data(), f.rows, act);
    // Reference values, in double.
    torch::Tensor th = Fixture::D(f.theta).requires_grad_(true);
    torch::Tensor ctx = Fixture::D(f.context).requires_grad_(true);
    const auto dist = f.policy->Forward(Fixture::D(f.obs).view({f.rows, c.spec.obs_dim}), ctx, th);
    const torch::Tensor out = c.spec.head == HeadKind::kGaussian ? dist.mean : dist.logits;
    ExpectClose({act.out.begin(), act.out.begin() + f.rows * c.spec.action_dim}, out.detach(),
                "forward");
    // Gradient of L = Σ c·log π.
    const torch::Tensor loss = f.Loss(th, ctx);
    std::vector<torch::Tensor> inputs{th};
    if (has_ctx) inputs.push_back(ctx);
    const auto grads = torch::autograd::grad({loss}, inputs, {}, true, true);
    std::vector<float> d_out(static_cast<size_t>(f.rows * c.spec.action_dim));
    std::vector<float> g(f.theta.size(), 0.0f), gc(f.context.size(), 0.0f);
    head.LogProbGradient(act.out.data(), f.actions.data(), f.coef.data(), f.rows, f.theta.data(),
                         d_out.data(), g.data());
    engine.Backward(f.theta.data(), act, d_out.data(), g.data(), has_ctx ? gc.data() : nullptr);
    ExpectClose(g, grads[0], "gradient theta");
    if (has_ctx) ExpectClose(gc, grads[1], "gradient context");
    // Hessian–vector product along (dθ, dc) jointly: ∇(∇L · v).
    torch::Tensor gv = (grads[0] * Fixture::D(f.dtheta)).sum();
    if (has_ctx) gv = gv + (grads[1] * Fixture::D(f.dcontext)).sum();
    const auto hv = torch::autograd::grad({gv}, inputs, {}, false, false, true);
    MlpTangents tan;
    engine.TangentForward(f.theta.data(), act, f.dtheta.data(),
                          has_ctx ? f.dcontext.data() : nullptr, tan);
    std::vector<float> dd_out(d_out.size()), hg(f.theta.size(), 0.0f), hc(f.context.size(), 0.0f);
    head.LogProbGradientTangent(act.out.data(), tan.out.data(), f.actions.data(), f.coef.data(),
                                f.rows, f.theta.data(), f.dtheta.data(), dd_out.data(), hg.data());
    engine.TangentBackward(f.theta.data(), act, tan, dd_out.data(), f.dtheta.data(),
                           has_ctx ? f.dcontext.data() : nullptr, hg.data(),
                           has_ctx ? hc.data() : nullptr);
    const torch::Tensor hv_theta = hv[0].defined() ? hv[0] : torch::zeros_like(th);
    ExpectClose(hg, hv_theta, "Hv theta");
    if (has_ctx) ExpectClose(hc, hv[1].defined() ? hv[1] : torch::zeros_like(ctx), "Hv context");
  }
}

TEST(MlpEngine, FisherProductIsTheKlHessianAtTheOldPolicy) {
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    Fixture f(c.spec);
    const bool has_ctx = c.spec.context_dim > 0;
    MlpEngine engine(f.layout);
    PolicyHead head(f.layout);
    // Autograd: KL(π_θ ‖ π_θ detached), mean over rows, Hessian along dθ by double backprop.
    torch::Tensor th = Fixture::D(f.theta).requires_grad_(true);
    const torch::Tensor ctx = Fixture::D(f.context);
    const auto obs = Fixture::D(f.obs).view({f.rows, c.spec.obs_dim});
    const auto dist = f.policy->Forward(obs, ctx, th);
    torch::Tensor kl = rl::KlDivergence(dist, dist.Detached());
    kl = kl.dim() == 2 ? kl.mean(1) : kl;  // Gaussian: averaged over action dimensions
    const torch::Tensor weights = Fixture::D(f.coef).abs();
    const torch::Tensor total = (kl * weights).sum();
    const auto g = torch::autograd::grad({total}, {th}, {}, true, true)[0];
    const auto hv = torch::autograd::grad({(g * Fixture::D(f.dtheta)).sum()}, {th})[0];
    // Engine: J dθ, κ F (J dθ), Jᵀ(·); κ_r = |c_r| / A for Gaussians (the mean over dimensions).
    MlpActivations act;
    engine.Forward(f.theta.data(), has_ctx ? f.context.data() : nullptr, f.obs.data(), f.rows, act);
    std::vector<float> kappa(static_cast<size_t>(f.rows));
    for (int64_t r = 0; r < f.rows; ++r) {
      kappa[static_cast<size_t>(r)] =
          std::abs(f.coef[static_cast<size_t>(r)]) /
          static_cast<float>(c.spec.head == HeadKind::kGaussian ? c.spec.action_dim : 1);
    }
    MlpTangents tan;
    engine.TangentForward(f.theta.data(), act, f.dtheta.data(), nullptr, tan);
    std::vector<float> w(static_cast<size_t>(f.rows * c.spec.action_dim)), out(f.theta.size(), 0);
    head.KlFisherProduct(act.out.data(), tan.out.data(), kappa.data(), f.rows, f.theta.data(),
                         f.dtheta.data(), w.data(), out.data());
    engine.Backward(f.theta.data(), act, w.data(), out.data(), nullptr);
    ExpectClose(out, hv, "Fisher product");
    // The KL value at other parameters and its gradient (the finite-difference HVP's pieces).
    std::vector<float> theta2 = f.theta;
    for (size_t i = 0; i < theta2.size(); ++i) theta2[i] += 0.05f * f.dtheta[i];
    MlpActivations act2;
    engine.Forward(theta2.data(), has_ctx ? f.context.data() : nullptr, f.obs.data(), f.rows, act2);
    torch::Tensor th2 = Fixture::D(theta2).requires_grad_(true);
    const auto dist2 = f.policy->Forward(obs, ctx, th2);
    torch::Tensor kl2 = rl::KlDivergence(dist2, dist.Detached());
    kl2 = kl2.dim() == 2 ? kl2.mean(1) : kl2;
    const torch::Tensor total2 = (kl2 * weights).sum();
    const double engine_kl = head.Kl(act2.out.data(), act.out.data(), kappa.data(), f.rows,
                                     theta2.data(), f.theta.data());
    EXPECT_NEAR(engine_kl, total2.item<double>(), 1e-4 * std::abs(total2.item<double>()) + 1e-9);
    const auto g2 = torch::autograd::grad({total2}, {th2})[0];
    std::vector<float> d2(w.size()), gk(f.theta.size(), 0.0f);
    head.KlGradient(act2.out.data(), act.out.data(), kappa.data(), f.rows, theta2.data(),
                    f.theta.data(), d2.data(), gk.data());
    engine.Backward(theta2.data(), act2, d2.data(), gk.data(), nullptr);
    ExpectClose(gk, g2, "KL gradient", 1e-3);
  }
}

}  // namespace mlp_engine_test
}  // namespace
}  // namespace neuromod::metarl
