#include "neuromod/rl/gaussian/gaussian_actor_critic.h"

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"
#include "neuromod/rl/networks.h"

namespace neuromod::rl {

std::vector<torch::Tensor> GaussianActorCriticImpl::OptimizerParameters() {
  std::vector<torch::Tensor> out;
  for (auto& p : parameters()) {
    if (p.requires_grad()) out.push_back(p);
  }
  return out;
}

Activation ParseActivation(const std::string& name, const std::string& key) {
  if (name == "tanh") return Activation::kTanh;
  if (name == "relu") return Activation::kRelu;
  throw ConfigError(key + ": '" + name + "' is not allowed; expected one of: tanh, relu");
}

LogStdKind ParseLogStdKind(const std::string& name, const std::string& key) {
  if (name == "head") return LogStdKind::kHead;
  if (name == "parameter") return LogStdKind::kParameter;
  throw ConfigError(key + ": '" + name + "' is not allowed; expected one of: head, parameter");
}

torch::Tensor Activate(const torch::Tensor& x, Activation activation) {
  return activation == Activation::kTanh ? torch::tanh(x) : torch::relu(x);
}

namespace {
std::string Indexed(const std::string& base, int i, int n) {
  return n > 1 ? base + "_" + std::to_string(i) : base;
}
}  // namespace

GaussianMlpActorCriticImpl::GaussianMlpActorCriticImpl(const GaussianNetOptions& options,
                                                       at::Generator generator)
    : options_(options) {
  NEUROMOD_CHECK(!options.hidden_sizes().empty(), "the bodies need at least one hidden layer");
  NEUROMOD_CHECK(options.num_heads() >= 1, "num_heads must be >= 1");
  NEUROMOD_CHECK(options.log_std_min() <= options.log_std_max(), "log_std_min > log_std_max");
  for (auto* body : {&actor_body_, &critic_body_}) {
    const std::string name = body == &actor_body_ ? "actor_body_" : "critic_body_";
    int64_t in = options.input_dim();
    for (size_t i = 0; i < options.hidden_sizes().size(); ++i) {
      const int64_t out = options.hidden_sizes()[i];
      body->push_back(
          register_module(name + std::to_string(i), OrthogonalLinear(in, out, 1.0, generator)));
      in = out;
    }
  }
  const int64_t feature = options.hidden_sizes().back();
  const int n = options.num_heads();
  const double s = options.head_init_scale();
  for (int h = 0; h < n; ++h) {
    mean_heads_.push_back(register_module(
        Indexed("mean", h, n), OrthogonalLinear(feature, options.action_dim(), s, generator)));
    value_heads_.push_back(
        register_module(Indexed("value", h, n), OrthogonalLinear(feature, 1, s, generator)));
    if (options.log_std() == LogStdKind::kHead) {
      log_std_heads_.push_back(register_module(
          Indexed("log_std", h, n), OrthogonalLinear(feature, options.action_dim(), s, generator)));
    } else {
      log_std_params_.push_back(
          register_parameter(Indexed("log_std", h, n), torch::zeros({1, options.action_dim()})));
    }
  }
}

GaussianOutput GaussianMlpActorCriticImpl::Forward(const torch::Tensor& encoded_obs) {
  torch::Tensor a = encoded_obs, c = encoded_obs;
  for (auto& layer : actor_body_) a = Activate(layer->forward(a), options_.activation());
  for (auto& layer : critic_body_) c = Activate(layer->forward(c), options_.activation());
  const auto h = static_cast<size_t>(head_);
  const torch::Tensor raw_log_std =
      options_.log_std() == LogStdKind::kHead ? log_std_heads_[h]->forward(a) : log_std_params_[h];
  return {mean_heads_[h]->forward(a),
          torch::clamp(raw_log_std, options_.log_std_min(), options_.log_std_max()),
          value_heads_[h]->forward(c).squeeze(-1)};
}

void GaussianMlpActorCriticImpl::SetTask(int task_index, bool new_task) {
  (void)new_task;
  if (options_.num_heads() == 1) return;
  NEUROMOD_CHECK(task_index >= 0 && task_index < options_.num_heads(), "head ", task_index,
                 " out of range");
  head_ = task_index;
}

std::vector<torch::Tensor> GaussianMlpActorCriticImpl::TrainableParameters() {
  if (options_.num_heads() == 1) return OptimizerParameters();
  std::vector<torch::Tensor> out;
  for (auto* body : {&actor_body_, &critic_body_}) {
    for (auto& layer : *body) {
      out.push_back(layer->weight);
      out.push_back(layer->bias);
    }
  }
  const auto h = static_cast<size_t>(head_);
  for (auto* layer : {&mean_heads_[h], &value_heads_[h]}) {
    out.push_back((*layer)->weight);
    out.push_back((*layer)->bias);
  }
  if (options_.log_std() == LogStdKind::kHead) {
    out.push_back(log_std_heads_[h]->weight);
    out.push_back(log_std_heads_[h]->bias);
  } else {
    out.push_back(log_std_params_[h]);
  }
  return out;
}

}  // namespace neuromod::rl
