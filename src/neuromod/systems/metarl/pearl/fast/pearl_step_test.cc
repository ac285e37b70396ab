// The hand-differentiated PEARL step against the LibTorch reference path (PearlLearner::TrainStep,
// itself checked against the authors' code in pearl_golden_test): the same initial weights, the
// same batches and noise draws, three steps; losses, every network's gradients and parameters
// (the target V̄ included) must agree, and the result must not depend on the
// thread count.
#include "neuromod/systems/metarl/pearl/fast/pearl_step.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/sac/tanh_gaussian_policy.h"
#include "neuromod/systems/metarl/pearl/pearl_learner.h"
#include "neuromod/systems/metarl/pearl/pearl_options.h"
#include "neuromod/systems/metarl/pearl/pearl_posterior.h"

namespace neuromod::metarl::fast {
namespace {
namespace pearl_step_test {

std::vector<float> Flatten(torch::nn::Module& m, bool grads = false) {
  std::vector<torch::Tensor> tensors = m.parameters();
  if (grads) {
    for (torch::Tensor& t : tensors) t = t.grad();
  }
  std::vector<float> out;
  FlattenTensors(tensors, out);
  return out;
}

struct Data {
  int64_t t, b, n, o, a;
  std::vector<float> obs, actions, rewards, next_obs, terminals, context, z_noise, action_noise;
};

Data MakeData(int64_t t, int64_t b, int64_t n, int64_t o, int64_t a, uint32_t seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<float> normal;
  std::uniform_real_distribution<float> uniform(-0.95f, 0.95f);
  Data d{t, b, n, o, a, {}, {}, {}, {}, {}, {}, {}, {}};
  auto fill = [&](std::vector<float>& v, int64_t size, auto&& draw) {
    v.resize(static_cast<size_t>(size));
    for (float& x : v) x = draw();
  };
  fill(d.obs, t * b * o, [&] { return normal(gen); });
  fill(d.actions, t * b * a, [&] { return uniform(gen); });
  fill(d.rewards, t * b, [&] { return normal(gen); });
  fill(d.next_obs, t * b * o, [&] { return normal(gen); });
  fill(d.terminals, t * b, [&] { return uniform(gen) > 0.8f ? 1.0f : 0.0f; });
  fill(d.context, t * n * (o + a + 1), [&] { return normal(gen); });
  fill(d.z_noise, t * 5, [&] { return normal(gen); });
  fill(d.action_noise, t * b * a, [&] { return normal(gen); });
  return d;
}

torch::Tensor View(std::vector<float>& v, std::vector<int64_t> shape) {
  return torch::from_blob(v.data(), shape, torch::kFloat).clone();
}

PearlBatch TorchBatch(Data& d) {
  PearlBatch b;
  b.obs = View(d.obs, {d.t, d.b, d.o});
  b.actions = View(d.actions, {d.t, d.b, d.a});
  b.rewards = View(d.rewards, {d.t, d.b, 1});
  b.next_obs = View(d.next_obs, {d.t, d.b, d.o});
  b.terminals = View(d.terminals, {d.t, d.b, 1});
  b.context = View(d.context, {d.t, d.n, d.o + d.a + 1});
  b.z_noise = View(d.z_noise, {d.t, 5});
  b.action_noise = View(d.action_noise, {d.t * d.b, d.a});
  return b;
}

PearlStepBatch FastBatch(const Data& d) {
  PearlStepBatch b;
  b.tasks = d.t;
  b.batch = d.b;
  b.context = d.n;
  b.obs = d.obs.data();
  b.actions = d.actions.data();
  b.rewards = d.rewards.data();
  b.next_obs = d.next_obs.data();
  b.terminals = d.terminals.data();
  b.context_rows = d.context.data();
  b.z_noise = d.z_noise.data();
  b.action_noise = d.action_noise.data();
  return b;
}

// max |x − y| / max |y|.
double RelativeError(const std::vector<float>& x, const std::vector<float>& y) {
  EXPECT_EQ(x.size(), y.size());
  double diff = 0.0, scale = 0.0;
  for (size_t i = 0; i < x.size() && i < y.size(); ++i) {
    diff = std::max(diff, static_cast<double>(std::abs(x[i] - y[i])));
    scale = std::max(scale, static_cast<double>(std::abs(y[i])));
  }
  return scale > 0.0 ? diff / scale : diff;
}

// max |x − y|. (Adam's first steps move a weight by ≈ lr·sign(g), so a gradient at rounding
// level could flip a weight by 2·lr; on these batches none does: the largest difference after
// three steps is ~2e-7.)
double ParameterError(const std::vector<float>& x, const std::vector<float>& y) {
  EXPECT_EQ(x.size(), y.size());
  double diff = 0.0;
  for (size_t i = 0; i < x.size() && i < y.size(); ++i) {
    diff = std::max(diff, static_cast<double>(std::abs(x[i] - y[i])));
  }
  return diff;
}

struct Case {
  std::string name;
  bool npn;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class PearlStepTest : public ::testing::TestWithParam<Case> {};

TEST_P(PearlStepTest, ThreeStepsEqualTheLibTorchPath) {
  PearlOptions options = PearlPreset("point-robot");
  options.policy = GetParam().npn ? "npn" : "spn";
  options.nm_size = 4;
  options.net_size = 32;
  options.encoder_size = 24;
  options.engine = "libtorch";
  const int64_t o = 3, a = 2;
  torch::manual_seed(0);
  PearlLearner learner(options, o, a, 7);

  PearlStep fast(FastStepShapes(options, o, a), FastStepHyper(options));
  torch::nn::Module* modules[kPearlNets] = {learner.encoder().get(),   learner.qf1().get(),
                                            learner.qf2().get(),       learner.vf().get(),
                                            learner.target_vf().get(), learner.policy().get()};
  const char* names[kPearlNets] = {"encoder", "qf1", "qf2", "vf", "target_vf", "policy"};
  for (int n = 0; n < kPearlNets; ++n) {
    const std::vector<float> p = Flatten(*modules[n]);
    ASSERT_EQ(static_cast<int64_t>(p.size()), fast.net(static_cast<PearlNet>(n)).num_parameters())
        << names[n];
    fast.parameters(static_cast<PearlNet>(n)) = p;
  }
  for (int step = 0; step < 3; ++step) {
    SCOPED_TRACE("step " + std::to_string(step));
    Data d = MakeData(3, 16, 10, o, a, 100 + static_cast<uint32_t>(step));
    const PearlLosses ref = learner.TrainStep(TorchBatch(d));
    const PearlStepLosses got = fast.Step(FastBatch(d));
    EXPECT_NEAR(got.qf_loss, ref.qf_loss, 1e-5 * (1 + std::abs(ref.qf_loss)));
    EXPECT_NEAR(got.vf_loss, ref.vf_loss, 1e-5 * (1 + std::abs(ref.vf_loss)));
    EXPECT_NEAR(got.policy_loss, ref.policy_loss, 1e-5 * (1 + std::abs(ref.policy_loss)));
    EXPECT_NEAR(got.kl_div, ref.kl_div, 1e-5 * (1 + std::abs(ref.kl_div)));
    EXPECT_NEAR(got.z_mean_abs, ref.z_mean_abs, 1e-5);
    EXPECT_NEAR(got.z_variance, ref.z_variance, 1e-5);
    for (int n = 0; n < kPearlNets; ++n) {
      SCOPED_TRACE(names[n]);
      const auto net = static_cast<PearlNet>(n);
      if (net != kTargetV) {
        const std::vector<float> g = Flatten(*modules[n], /*grads=*/true);
        const double gerr = RelativeError(fast.gradients(net), g);
        EXPECT_LT(gerr, 1e-5) << "gradient";
        if (step == 2) {
          std::printf("[fast pearl] %-4s %-9s step %d: gradient %.2e\n", GetParam().name.c_str(),
                      names[n], step, gerr);
        }
      }
      const double perr = ParameterError(fast.parameters(net), Flatten(*modules[n]));
      EXPECT_LT(perr, 1e-6) << "parameters";
      if (step == 2) {
        std::printf("[fast pearl] %-4s %-9s step %d: parameters %.2e\n", GetParam().name.c_str(),
                    names[n], step, perr);
      }
    }
  }
}

TEST_P(PearlStepTest, ThreadCountDoesNotChangeTheBits) {
  PearlStepShapes shapes;
  shapes.obs_dim = 3;
  shapes.action_dim = 2;
  shapes.net_size = 32;
  shapes.encoder_size = 24;
  shapes.nm_size = GetParam().npn ? 4 : 0;
  std::vector<std::vector<float>> results;
  for (int threads : {1, 2, 3}) {
    PearlStep fast(shapes, PearlStepHyper{});
    fast.set_threads(threads);
    std::mt19937 gen(5);
    std::uniform_real_distribution<float> init(-0.2f, 0.2f);
    for (int n = 0; n < kPearlNets; ++n) {
      for (float& p : fast.parameters(static_cast<PearlNet>(n))) p = init(gen);
    }
    std::vector<float> all;
    for (int step = 0; step < 2; ++step) {
      const Data d = MakeData(4, 8, 6, 3, 2, 9 + static_cast<uint32_t>(step));
      const PearlStepLosses l = fast.Step(FastBatch(d));
      all.push_back(static_cast<float>(l.qf_loss));
      all.push_back(static_cast<float>(l.policy_loss));
    }
    for (int n = 0; n < kPearlNets; ++n) {
      const auto& p = fast.parameters(static_cast<PearlNet>(n));
      all.insert(all.end(), p.begin(), p.end());
    }
    results.push_back(all);
  }
  EXPECT_EQ(results[0], results[1]);
  EXPECT_EQ(results[0], results[2]);
}

// The learner with either engine, the noise drawn from its own generator: the same run up to
// rounding (weights and Adam moments read back through the modules), and a checkpoint taken
// between fast steps resumes bit for bit.
PearlOptions SmallOptions(const std::string& policy, const std::string& engine) {
  PearlOptions options = PearlPreset("point-robot");
  options.policy = policy;
  options.nm_size = 4;
  options.net_size = 32;
  options.encoder_size = 24;
  options.engine = engine;
  return options;
}

std::vector<float> AllState(PearlLearner& l) {
  std::vector<float> out;
  for (torch::nn::Module* m : {static_cast<torch::nn::Module*>(l.encoder().get()),
                               static_cast<torch::nn::Module*>(l.qf1().get()),
                               static_cast<torch::nn::Module*>(l.qf2().get()),
                               static_cast<torch::nn::Module*>(l.vf().get()),
                               static_cast<torch::nn::Module*>(l.target_vf().get()),
                               static_cast<torch::nn::Module*>(l.policy().get())}) {
    const std::vector<float> p = Flatten(*m);
    out.insert(out.end(), p.begin(), p.end());
  }
  for (torch::optim::Adam* opt : {&l.context_optimizer(), &l.qf1_optimizer(), &l.qf2_optimizer(),
                                  &l.vf_optimizer(), &l.policy_optimizer()}) {
    for (const auto& group : opt->param_groups()) {
      for (const torch::Tensor& p : group.params()) {
        const auto it = opt->state().find(c10::guts::to_string(p.unsafeGetTensorImpl()));
        if (it == opt->state().end()) continue;
        const auto& s = static_cast<const torch::optim::AdamParamState&>(*it->second);
        out.push_back(static_cast<float>(s.step()));
        for (const torch::Tensor& t : {s.exp_avg(), s.exp_avg_sq()}) {
          const torch::Tensor c = t.contiguous().view(-1);
          out.insert(out.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
        }
      }
    }
  }
  return out;
}

TEST_P(PearlStepTest, LearnerEnginesAgreeAndTheFastOneResumesBitForBit) {
  const std::string policy = GetParam().npn ? "npn" : "spn";
  PearlLearner reference(SmallOptions(policy, "libtorch"), 3, 2, 11);
  PearlLearner fast(SmallOptions(policy, "fast"), 3, 2, 11);
  ASSERT_TRUE(fast.fast_engine());
  ASSERT_FALSE(reference.fast_engine());
  std::vector<Data> batches;
  for (uint32_t k = 0; k < 4; ++k) batches.push_back(MakeData(3, 16, 10, 3, 2, 200 + k));
  for (int step = 0; step < 2; ++step) {
    const PearlLosses r = reference.TrainStep(TorchBatch(batches[static_cast<size_t>(step)]));
    const PearlLosses f = fast.TrainStep(TorchBatch(batches[static_cast<size_t>(step)]));
    EXPECT_NEAR(f.qf_loss, r.qf_loss, 1e-5 * (1 + std::abs(r.qf_loss)));
    EXPECT_NEAR(f.policy_loss, r.policy_loss, 1e-5 * (1 + std::abs(r.policy_loss)));
  }
  const std::vector<float> ref_state = AllState(reference), fast_state = AllState(fast);
  ASSERT_EQ(ref_state.size(), fast_state.size());
  double diff = 0.0;
  for (size_t i = 0; i < ref_state.size(); ++i) {
    diff = std::max(diff, static_cast<double>(std::abs(ref_state[i] - fast_state[i])));
  }
  EXPECT_LT(diff, 1e-5) << "weights and Adam moments of the two engines";
  // Acting reads the fast engine's weights.
  std::vector<float> a1(2), a2(2);
  const torch::Tensor z = torch::zeros({1, 5});
  reference.Act(std::vector<float>{0.1f, -0.2f, 0.3f}, z, true, a1);
  fast.Act(std::vector<float>{0.1f, -0.2f, 0.3f}, z, true, a2);
  EXPECT_NEAR(a1[0], a2[0], 1e-5);
  EXPECT_NEAR(a1[1], a2[1], 1e-5);

  // Checkpoint after two fast steps, two more steps; a fresh learner loads the checkpoint and
  // takes the same two steps: the same bits.
  const std::string path = ::testing::TempDir() + "/pearl_fast_" + policy + ".pt";
  fast.Save(path);
  for (int step = 2; step < 4; ++step)
    fast.TrainStep(TorchBatch(batches[static_cast<size_t>(step)]));
  PearlLearner resumed(SmallOptions(policy, "fast"), 3, 2, 999);
  resumed.Load(path);
  for (int step = 2; step < 4; ++step) {
    resumed.TrainStep(TorchBatch(batches[static_cast<size_t>(step)]));
  }
  EXPECT_EQ(AllState(resumed), AllState(fast));
  // Changing a module through its accessor reaches the next fast step.
  {
    torch::NoGradGuard no_grad;
    fast.policy()->parameters().front().fill_(0.0f);
  }
  fast.TrainStep(TorchBatch(batches[0]));
  // One Adam step from zero moves a weight by at most ≈ lr (3e-4); the initial weights are ~0.2.
  EXPECT_LT(fast.policy()->parameters().front().abs().max().item<float>(), 1e-3f);
}

TEST(PearlStepConstants, MatchTheReferencePath) {
  // pearl_step.cc's copies of the reference path's constants.
  EXPECT_EQ(kPearlMinVariance, 1e-7);
  EXPECT_EQ(rl::sac::kLogStdMin, -20.0);
  EXPECT_EQ(rl::sac::kLogStdMax, 2.0);
  EXPECT_EQ(rl::sac::kTanhEpsilon, 1e-6);
}

TEST(PearlStepInput, RefusesAStepWithoutContextOrNoise) {
  PearlStepShapes shapes;
  shapes.obs_dim = 2;
  shapes.action_dim = 2;
  shapes.net_size = 8;
  shapes.encoder_size = 8;
  PearlStep fast(shapes, PearlStepHyper{});
  Data d = MakeData(2, 4, 3, 2, 2, 1);
  PearlStepBatch b = FastBatch(d);
  b.z_noise = nullptr;
  EXPECT_THROW(fast.Step(b), std::exception);
  b = FastBatch(d);
  b.context = 0;
  EXPECT_THROW(fast.Step(b), std::exception);
}

INSTANTIATE_TEST_SUITE_P(Policies, PearlStepTest,
                         ::testing::Values(Case{"spn", false}, Case{"npn", true}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.name;
                         });

}  // namespace pearl_step_test
}  // namespace
}  // namespace neuromod::metarl::fast
