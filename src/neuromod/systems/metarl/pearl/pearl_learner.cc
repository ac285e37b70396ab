#include "neuromod/systems/metarl/pearl/pearl_learner.h"

#include <ATen/CPUGeneratorImpl.h>

#include <array>

#include "neuromod/core/rng.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/sac/sac_losses.h"

namespace neuromod::metarl {
namespace {
using rl::sac::RlkitMlp;
using rl::sac::RlkitMlpOptions;

std::unique_ptr<torch::optim::Adam> MakeAdam(torch::nn::Module& module, double lr) {
  return std::make_unique<torch::optim::Adam>(module.parameters(), torch::optim::AdamOptions(lr));
}
}  // namespace

PearlLearner::PearlLearner(const PearlOptions& options, int64_t obs_dim, int64_t action_dim,
                           uint64_t seed)
    : options_(options),
      obs_dim_(obs_dim),
      action_dim_(action_dim),
      device_(options.device == "cuda" ? torch::kCUDA : torch::kCPU),
      generator_(at::make_generator<at::CPUGeneratorImpl>(DeriveSeed(seed, 1))) {
  const int64_t latent = options.latent_size, net = options.net_size;
  const int64_t enc = options.encoder_size;
  at::Generator init = at::make_generator<at::CPUGeneratorImpl>(DeriveSeed(seed, 0));
  const std::vector<int64_t> hidden = {net, net, net};
  // launch_experiment.py's construction order: encoder, qf1, qf2, vf, policy.
  encoder_ =
      RlkitMlp(RlkitMlpOptions(context_dim(), 2 * latent).hidden_sizes({enc, enc, enc}), init);
  qf1_ = RlkitMlp(RlkitMlpOptions(obs_dim + action_dim + latent, 1).hidden_sizes(hidden), init);
  qf2_ = RlkitMlp(RlkitMlpOptions(obs_dim + action_dim + latent, 1).hidden_sizes(hidden), init);
  vf_ = RlkitMlp(RlkitMlpOptions(obs_dim + latent, 1).hidden_sizes(hidden), init);
  policy_ = rl::sac::TanhGaussianPolicy(
      rl::sac::TanhGaussianPolicyOptions(obs_dim + latent, action_dim)
          .hidden_sizes(hidden)
          .nm_size(options.policy == "npn" ? options.nm_size : 0),  // NM only in the actor
      init);
  target_vf_ = RlkitMlp(RlkitMlpOptions(obs_dim + latent, 1).hidden_sizes(hidden), init);
  rl::sac::HardUpdate(*vf_, *target_vf_);  // vf.copy()
  for (auto& p : target_vf_->parameters()) p.set_requires_grad(false);
  // Built (and initialised) on the CPU from the init generator, then moved: the same initial
  // weights on every device. The optimisers are created on the moved parameters.
  for (const NetSlot& slot : NetSlots()) slot.module->to(device_);
  policy_opt_ = MakeAdam(*policy_, options.policy_lr);
  qf1_opt_ = MakeAdam(*qf1_, options.qf_lr);
  qf2_opt_ = MakeAdam(*qf2_, options.qf_lr);
  vf_opt_ = MakeAdam(*vf_, options.vf_lr);
  context_opt_ = MakeAdam(*encoder_, options.context_lr);
  if (options.fast_engine()) {
    fast_ = std::make_unique<fast::PearlStep>(FastStepShapes(options, obs_dim, action_dim),
                                              FastStepHyper(options));
  }
}

PearlLearner::~PearlLearner() = default;

void PearlLearner::set_threads(int threads) {
  if (fast_ != nullptr) fast_->set_threads(threads);
}

namespace pearl_learner_internal {

// The Adam state of parameter p (created, zero, when the optimiser has not stepped it yet).
torch::optim::AdamParamState& AdamStateOf(torch::optim::Adam& optimizer, const torch::Tensor& p) {
  auto& states = optimizer.state();
  const std::string key = c10::guts::to_string(p.unsafeGetTensorImpl());
  auto it = states.find(key);
  if (it == states.end()) {
    auto state = std::make_unique<torch::optim::AdamParamState>();
    state->step(0);
    state->exp_avg(torch::zeros_like(p, at::MemoryFormat::Preserve));
    state->exp_avg_sq(torch::zeros_like(p, at::MemoryFormat::Preserve));
    it = states.insert({key, std::move(state)}).first;
  }
  return static_cast<torch::optim::AdamParamState&>(*it->second);
}

// The inverse of FlattenTensors: the flat values back into `tensors`.
void FromFlat(const std::vector<float>& flat, const std::vector<torch::Tensor>& tensors) {
  torch::NoGradGuard no_grad;
  size_t offset = 0;
  for (const torch::Tensor& t : tensors) {
    const auto n = static_cast<size_t>(t.numel());
    NEUROMOD_CHECK(offset + n <= flat.size(), "PEARL fast engine: parameter sizes differ");
    t.copy_(torch::from_blob(const_cast<float*>(flat.data() + offset), t.sizes(), torch::kFloat));
    offset += n;
  }
  NEUROMOD_CHECK(offset == flat.size(), "PEARL fast engine: parameter sizes differ");
}

}  // namespace pearl_learner_internal

fast::PearlStepShapes FastStepShapes(const PearlOptions& options, int64_t obs_dim,
                                     int64_t action_dim) {
  fast::PearlStepShapes shapes;
  shapes.obs_dim = obs_dim;
  shapes.action_dim = action_dim;
  shapes.latent = options.latent_size;
  shapes.net_size = options.net_size;
  shapes.encoder_size = options.encoder_size;
  shapes.nm_size = options.policy == "npn" ? options.nm_size : 0;
  return shapes;
}

fast::PearlStepHyper FastStepHyper(const PearlOptions& options) {
  fast::PearlStepHyper hyper;
  hyper.discount = options.discount;
  hyper.soft_target_tau = options.soft_target_tau;
  hyper.reward_scale = options.reward_scale;
  hyper.kl_lambda = options.kl_lambda;
  hyper.policy_mean_reg_weight = options.policy_mean_reg_weight;
  hyper.policy_std_reg_weight = options.policy_std_reg_weight;
  hyper.policy_lr = options.policy_lr;
  hyper.qf_lr = options.qf_lr;
  hyper.vf_lr = options.vf_lr;
  hyper.context_lr = options.context_lr;
  return hyper;
}

void FlattenTensors(const std::vector<torch::Tensor>& tensors, std::vector<float>& flat) {
  flat.clear();
  for (const torch::Tensor& t : tensors) {
    const torch::Tensor c = t.detach().contiguous().view(-1);
    flat.insert(flat.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  }
}

std::array<PearlLearner::NetSlot, fast::kPearlNets> PearlLearner::NetSlots() {
  return {{{encoder_.get(), context_opt_.get()},
           {qf1_.get(), qf1_opt_.get()},
           {qf2_.get(), qf2_opt_.get()},
           {vf_.get(), vf_opt_.get()},
           {target_vf_.get(), nullptr},
           {policy_.get(), policy_opt_.get()}}};
}

void PearlLearner::SyncToFast() {
  using namespace pearl_learner_internal;
  if (fast_ == nullptr || !fast_stale_) return;
  const auto slots = NetSlots();
  for (int n = 0; n < fast::kPearlNets; ++n) {
    const auto net = static_cast<fast::PearlNet>(n);
    const std::vector<torch::Tensor> params = slots[n].module->parameters();
    FlattenTensors(params, fast_->parameters(net));
    NEUROMOD_CHECK(
        static_cast<int64_t>(fast_->parameters(net).size()) == fast_->net(net).num_parameters(),
        "PEARL fast engine: network sizes differ from the modules'");
    if (slots[n].optimizer == nullptr) continue;
    fast::AdamState& adam = fast_->adam(net);
    std::vector<torch::Tensor> m, v;
    int64_t step = 0;
    for (const torch::Tensor& p : params) {
      torch::optim::AdamParamState& s = AdamStateOf(*slots[n].optimizer, p);
      step = s.step();
      m.push_back(s.exp_avg());
      v.push_back(s.exp_avg_sq());
    }
    adam.step = step;
    FlattenTensors(m, adam.exp_avg);
    FlattenTensors(v, adam.exp_avg_sq);
  }
  fast_stale_ = false;
}

void PearlLearner::SyncToTorch() {
  using namespace pearl_learner_internal;
  if (fast_ == nullptr || !torch_stale_) return;
  torch_stale_ = false;
  const auto slots = NetSlots();
  for (int n = 0; n < fast::kPearlNets; ++n) {
    const auto net = static_cast<fast::PearlNet>(n);
    const std::vector<torch::Tensor> params = slots[n].module->parameters();
    FromFlat(fast_->parameters(net), params);
    if (slots[n].optimizer == nullptr) continue;
    const fast::AdamState& adam = fast_->adam(net);
    std::vector<torch::Tensor> m, v;
    for (const torch::Tensor& p : params) {
      torch::optim::AdamParamState& s = AdamStateOf(*slots[n].optimizer, p);
      s.step(adam.step);
      m.push_back(s.exp_avg());
      v.push_back(s.exp_avg_sq());
    }
    if (!adam.exp_avg.empty()) {
      FromFlat(adam.exp_avg, m);
      FromFlat(adam.exp_avg_sq, v);
    }
  }
}

PearlLosses PearlLearner::FastTrainStep(const PearlBatch& host_batch) {
  SyncToFast();
  const int64_t t = host_batch.obs.size(0), b = host_batch.obs.size(1);
  const int64_t n = host_batch.context.size(1);
  // The noise in the LibTorch path's order: ε for z (SampleLatent), then for the actions.
  const torch::Tensor z_noise =
      host_batch.z_noise.defined()
          ? host_batch.z_noise
          : at::normal(0.0, 1.0, {t, options_.latent_size}, generator_, torch::kFloat);
  const torch::Tensor action_noise =
      host_batch.action_noise.defined()
          ? host_batch.action_noise
          : at::normal(0.0, 1.0, {t * b, action_dim_}, generator_, torch::kFloat);
  std::vector<torch::Tensor> keep;  // contiguous float copies where needed
  auto data = [&](const torch::Tensor& x) -> const float* {
    NEUROMOD_CHECK(x.scalar_type() == torch::kFloat && x.device().is_cpu(),
                   "PEARL fast engine: batches are float32 CPU tensors");
    keep.push_back(x.contiguous());
    return keep.back().data_ptr<float>();
  };
  fast::PearlStepBatch batch;
  batch.tasks = t;
  batch.batch = b;
  batch.context = n;
  batch.obs = data(host_batch.obs);
  batch.actions = data(host_batch.actions);
  batch.rewards = data(host_batch.rewards);
  batch.next_obs = data(host_batch.next_obs);
  batch.terminals = data(host_batch.terminals);
  batch.context_rows = data(host_batch.context);
  batch.z_noise = data(z_noise);
  batch.action_noise = data(action_noise);
  const fast::PearlStepLosses l = fast_->Step(batch);
  torch_stale_ = true;
  PearlLosses out;
  out.qf_loss = l.qf_loss;
  out.vf_loss = l.vf_loss;
  out.policy_loss = l.policy_loss;
  out.kl_div = l.kl_div;
  out.z_mean_abs = l.z_mean_abs;
  out.z_variance = l.z_variance;
  return out;
}

GaussianPosterior PearlLearner::InferPosterior(const torch::Tensor& context) {
  SyncToTorch();
  const int64_t tasks = context.size(0), n = context.size(1);
  if (n == 0) return UnitPrior(tasks, options_.latent_size, context.options().device(device_));
  const torch::Tensor params =
      encoder_->forward(context.to(device_).reshape({tasks * n, context_dim()}))
          .view({tasks, n, -1});
  return PosteriorFromEncoderOutput(params, options_.latent_size);
}

PearlLosses PearlLearner::TrainStep(const PearlBatch& host_batch) {
  if (fast_ != nullptr) return FastTrainStep(host_batch);
  // The batch arrives on the CPU (the replay buffers); no copy when the networks are there too.
  PearlBatch batch;
  using Field = torch::Tensor PearlBatch::*;
  for (Field field : {&PearlBatch::obs, &PearlBatch::actions, &PearlBatch::rewards,
                      &PearlBatch::next_obs, &PearlBatch::terminals, &PearlBatch::context,
                      &PearlBatch::z_noise, &PearlBatch::action_noise}) {
    if ((host_batch.*field).defined()) batch.*field = (host_batch.*field).to(device_);
  }
  const int64_t t = batch.obs.size(0), b = batch.obs.size(1);
  // 1. Posterior and z, one per task, repeated for its B samples.
  const GaussianPosterior posterior = InferPosterior(batch.context);
  const torch::Tensor z = batch.z_noise.defined() ? LatentFromNoise(posterior, batch.z_noise)
                                                  : SampleLatent(posterior, generator_);
  const torch::Tensor task_z = z.repeat_interleave(b, 0);  // [T·B, latent]
  const torch::Tensor task_z_detached = task_z.detach();
  const torch::Tensor obs = batch.obs.reshape({t * b, obs_dim_});
  const torch::Tensor actions = batch.actions.reshape({t * b, action_dim_});
  const torch::Tensor next_obs = batch.next_obs.reshape({t * b, obs_dim_});
  const torch::Tensor rewards = batch.rewards.reshape({t * b, 1});
  const torch::Tensor terminals = batch.terminals.reshape({t * b, 1});

  // 2. Forward passes.
  const torch::Tensor policy_in = torch::cat({obs, task_z_detached}, 1);
  const rl::sac::TanhGaussianOutput pi =
      batch.action_noise.defined() ? policy_->ForwardWithNoise(policy_in, batch.action_noise)
                                   : policy_->forward(policy_in, generator_);
  const torch::Tensor q1_pred = qf1_->forward(torch::cat({obs, actions, task_z}, 1));
  const torch::Tensor q2_pred = qf2_->forward(torch::cat({obs, actions, task_z}, 1));
  const torch::Tensor v_pred = vf_->forward(torch::cat({obs, task_z_detached}, 1));
  torch::Tensor target_v;
  {
    torch::NoGradGuard no_grad;
    target_v = target_vf_->forward(torch::cat({next_obs, task_z}, 1));
  }

  // 3. Encoder (KL + critic) and critic steps.
  context_opt_->zero_grad();
  const torch::Tensor kl_div = KlToUnitPrior(posterior);
  (options_.kl_lambda * kl_div).backward({}, /*retain_graph=*/true);
  qf1_opt_->zero_grad();
  qf2_opt_->zero_grad();
  const torch::Tensor q_target =
      rl::sac::QTarget(rewards, terminals, target_v, options_.reward_scale, options_.discount);
  const torch::Tensor qf_loss = rl::sac::TwinQLoss(q1_pred, q2_pred, q_target);
  qf_loss.backward();
  qf1_opt_->step();
  qf2_opt_->step();
  context_opt_->step();

  // 4. Value step against the updated critics.
  const torch::Tensor new_in = torch::cat({obs, pi.action, task_z_detached}, 1);
  const torch::Tensor min_q_new = torch::min(qf1_->forward(new_in), qf2_->forward(new_in));
  const torch::Tensor vf_loss = rl::sac::VLoss(v_pred, rl::sac::VTarget(min_q_new, pi.log_prob));
  vf_opt_->zero_grad();
  vf_loss.backward();
  vf_opt_->step();
  rl::sac::SoftUpdate(*vf_, *target_vf_, options_.soft_target_tau);

  // 5. Policy step.
  const rl::sac::PolicyLossTerms policy_loss =
      rl::sac::PolicyLoss(pi.log_prob, min_q_new, pi.mean, pi.log_std,
                          options_.policy_mean_reg_weight, options_.policy_std_reg_weight);
  // Only the actor's gradients: backward() would also compute the critics' weight gradients
  // along min(Q1, Q2)(s, ã, z̄) — the two networks' weight-gradient products, ~10% of the step's
  // arithmetic — which oyster computes and then discards (its next step zeroes the critics'
  // gradients before using them). autograd::grad runs only the part of the graph that reaches
  // the actor's parameters; their gradients are the same sums.
  policy_opt_->zero_grad();
  std::vector<torch::Tensor> policy_params = policy_->parameters();
  const std::vector<torch::Tensor> policy_grads =
      torch::autograd::grad({policy_loss.total}, policy_params, /*grad_outputs=*/{},
                            /*retain_graph=*/false, /*create_graph=*/false, /*allow_unused=*/true);
  for (size_t i = 0; i < policy_params.size(); ++i) {
    // A returned gradient may be a view (e.g. of a split); the optimiser's zero_grad()
    // detaches gradients in place, which views refuse, so those are stored as copies.
    const torch::Tensor& g = policy_grads[i];
    if (g.defined()) policy_params[i].mutable_grad() = g.is_view() ? g.clone() : g;
  }
  policy_opt_->step();

  PearlLosses out;
  out.qf_loss = qf_loss.item<double>();
  out.vf_loss = vf_loss.item<double>();
  out.policy_loss = policy_loss.total.item<double>();
  out.kl_div = kl_div.item<double>();
  out.z_mean_abs = posterior.mean[0].abs().mean().item<double>();
  out.z_variance = posterior.variance[0].mean().item<double>();
  return out;
}

void PearlLearner::Act(std::span<const float> obs, const torch::Tensor& z, bool deterministic,
                       std::span<float> action) {
  SyncToTorch();
  torch::NoGradGuard no_grad;
  const torch::Tensor o =
      torch::from_blob(const_cast<float*>(obs.data()), {1, obs_dim_}, torch::kFloat).to(device_);
  const rl::sac::TanhGaussianOutput out = policy_->forward(
      torch::cat({o, z.to(device_).reshape({1, -1})}, 1), generator_, deterministic);
  const torch::Tensor host = out.action.to(torch::kCPU).contiguous();
  const float* a = host.data_ptr<float>();
  std::copy(a, a + action_dim_, action.begin());
}

}  // namespace neuromod::metarl
