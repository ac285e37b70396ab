// PPO cost on the CT-graph network (152 → 200 → 200 → 200 → {3, 1}): one iteration's update (64
// minibatches of 8), 128 batched rollout forwards for 4 workers, for the plain and the masked
// (Mask BLC, second task, so the linear combination is active) networks, plus the bare matrix
// multiplies of the same shapes as a floor, and one full TrainIteration on a trivial environment.
//
// torch::set_num_threads(1) is set deliberately: these tensors are far too small for intra-op
// parallelism to pay off, and a run of the experiment uses one thread per seed (2 cores → two
// seeds side by side), so single-thread figures are the relevant ones. OpenBLAS's own thread pool
// is set to 1 as well (torch::set_num_threads does not reach it; its spinning workers doubled the
// update time).
#include <ATen/CPUGeneratorImpl.h>
#include <benchmark/benchmark.h>

#include "neuromod/agents/ppo_agent.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/nn/runtime.h"
#include "neuromod/rl/networks.h"
#include "neuromod/rl/ppo/bandit_test_env.h"
#include "neuromod/rl/ppo/ppo.h"
#include "neuromod/systems/masks/mask_network.h"

namespace neuromod::rl {
namespace {

const bool kSingleThread = [] {
  torch::set_num_threads(1);
  nn::SetBlasThreads(1);  // OpenBLAS's pool is not covered by torch::set_num_threads
  return true;
}();

constexpr int64_t kInput = 152;
constexpr int64_t kActions = 3;

// kind 0: plain (hand-differentiated); 1: masked, BLC on its second task (combination active);
// 2: masked, first task; 3: plain on LibTorch autograd (the reference path); 4: masked, BLC on its
// eighth task.
std::shared_ptr<ActorCriticImpl> MakeNet(int64_t kind, at::Generator gen) {
  if (kind == 0 || kind == 3) {
    return std::make_shared<CategoricalActorCriticNetImpl>(
        ActorCriticNetOptions(kInput, kActions).manual_gradients(kind == 0), gen);
  }
  auto net = std::make_shared<systems::masks::MaskActorCriticNetImpl>(
      systems::masks::MaskNetOptions(kInput, kActions)
          .mask(nn::MaskedLayerOptions().num_tasks(8).combination(
              nn::MaskCombination::kBalancedLinear)),
      gen);
  net->SetTask(0, true);
  if (kind == 2) return net;
  // kind 1: the second task; kind 4: the last of 8 (seven previous score tensors to combine).
  const int task = kind == 4 ? 7 : 1;
  for (int t = 1; t <= task; ++t) {
    net->EndTask();
    net->SetTask(t, true);
  }
  return net;
}

PpoSamples FakeSamples(at::Generator& gen) {
  return {torch::rand({512, kInput}, gen), torch::randint(0, kActions, {512}, gen),
          torch::full({512}, std::log(1.0f / 3)), torch::randn({512}, gen),
          torch::randn({512}, gen)};
}

void BM_PpoUpdate(benchmark::State& state) {
  (void)kSingleThread;
  auto gen = at::make_generator<at::CPUGeneratorImpl>(1);
  auto net = MakeNet(state.range(0), gen);
  Ppo ppo(PpoOptions{}, net, net->TrainableParameters(), gen,
          ObservationEncoder(env::Space::Box({144}, env::DType::kUInt8, 0, 255), 8));
  const PpoSamples samples = FakeSamples(gen);
  for (auto _ : state) {
    PpoIterationStats stats;
    ppo.Update(samples, {}, stats);
    benchmark::DoNotOptimize(stats.policy_loss);
  }
  const char* labels[] = {"plain", "masked (BLC, task 1)", "masked (task 0, no combination)",
                          "plain, LibTorch autograd", "masked (BLC, task 7)"};
  state.SetLabel(labels[state.range(0)]);
}
BENCHMARK(BM_PpoUpdate)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Arg(4)->Unit(benchmark::kMillisecond);

void BM_RolloutInference(benchmark::State& state) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(1);
  auto net = MakeNet(state.range(0), gen);
  const torch::Tensor x = torch::rand({128, 4, kInput}, gen);
  torch::NoGradGuard no_grad;
  // The forward PPO's rollout runs: the hand-written one (both networks have it).
  float logits[4 * kActions], values[4];
  for (auto _ : state) {
    for (int64_t t = 0; t < 128; ++t) {
      net->ManualForward(x.data_ptr<float>() + t * 4 * kInput, 4, logits, values);
      benchmark::DoNotOptimize(torch::rand({4}, gen).data_ptr<float>());
      benchmark::DoNotOptimize(logits[0]);
    }
  }
  state.SetLabel(state.range(0) ? "masked, 128 steps x 4 workers" : "plain, 128 steps x 4 workers");
}
BENCHMARK(BM_RolloutInference)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Floor: just the matmuls. Update: per minibatch, forward x·Wᵀ and backward dX, dW per layer.
void BM_MatmulFloorUpdate(benchmark::State& state) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(1);
  const std::vector<std::pair<int64_t, int64_t>> shapes{
      {kInput, 200}, {200, 200}, {200, 200}, {200, kActions}, {200, 1}};
  std::vector<torch::Tensor> w, x, g;
  for (auto [in, out] : shapes) {
    w.push_back(torch::randn({out, in}, gen));
    x.push_back(torch::randn({8, in}, gen));
    g.push_back(torch::randn({8, out}, gen));
  }
  torch::NoGradGuard no_grad;
  for (auto _ : state) {
    for (int mb = 0; mb < 64; ++mb) {
      for (size_t l = 0; l < shapes.size(); ++l) {
        benchmark::DoNotOptimize(torch::mm(x[l], w[l].t()).data_ptr<float>());
        benchmark::DoNotOptimize(torch::mm(g[l], w[l]).data_ptr<float>());
        benchmark::DoNotOptimize(torch::mm(g[l].t(), x[l]).data_ptr<float>());
      }
    }
  }
}
BENCHMARK(BM_MatmulFloorUpdate)->Unit(benchmark::kMillisecond);

void BM_MatmulFloorInference(benchmark::State& state) {
  auto gen = at::make_generator<at::CPUGeneratorImpl>(1);
  const std::vector<std::pair<int64_t, int64_t>> shapes{
      {kInput, 200}, {200, 200}, {200, 200}, {200, kActions}, {200, 1}};
  std::vector<torch::Tensor> w, x;
  for (auto [in, out] : shapes) {
    w.push_back(torch::randn({out, in}, gen));
    x.push_back(torch::randn({4, in}, gen));
  }
  torch::NoGradGuard no_grad;
  for (auto _ : state) {
    for (int t = 0; t < 128; ++t) {
      for (size_t l = 0; l < shapes.size(); ++l) {
        benchmark::DoNotOptimize(torch::mm(x[l], w[l].t()).data_ptr<float>());
      }
    }
  }
}
BENCHMARK(BM_MatmulFloorInference)->Unit(benchmark::kMillisecond);

// A whole iteration (rollout + update) of mask-blc on its second task, 144-byte observations and
// 8 labels (the CT8 shapes), on an environment that costs nothing.
void BM_TrainIterationMaskBlc(benchmark::State& state) {
  lifelong::AgentContext c;
  c.observation_space = env::Space::Box({144}, env::DType::kUInt8, 0, 255);
  c.action_space = env::Space::Discrete(kActions);
  c.num_tasks = 8;
  c.label_dim = 8;
  c.seed = 1;
  c.threads = 1;
  auto agent =
      lifelong::MethodRegistry::Global().Get("mask-blc", "method").factory(Json::object(), c);
  std::vector<std::unique_ptr<env::Environment>> envs;
  for (int i = 0; i < 4; ++i)
    envs.push_back(std::make_unique<testing::BanditEnv>(1, kActions, 144));
  env::VectorEnv vec(std::move(envs));
  vec.Reset(0);
  agent->BeginTask({0, 0});
  agent->TrainIteration(vec);
  agent->EndTask();
  agent->BeginTask({1, 1});
  double env_s = 0, inf_s = 0, upd_s = 0;
  for (auto _ : state) {
    const auto stats = agent->TrainIteration(vec);
    env_s += stats.seconds_env;
    inf_s += stats.seconds_inference;
    upd_s += stats.seconds_update;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["env_ms"] = 1e3 * env_s / n;
  state.counters["inference_ms"] = 1e3 * inf_s / n;
  state.counters["update_ms"] = 1e3 * upd_s / n;
}
BENCHMARK(BM_TrainIterationMaskBlc)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace neuromod::rl
