// RMSprop over one flat buffer of parameters, with global-norm gradient clipping (thesis
// Table 5.14: RMSprop lr 1.5e-4, PyTorch defaults α = 0.99, eps = 1e-8; clip 5).
//
// The parameters handed in are re-pointed (`Tensor::set_`) into one contiguous storage and their
// `.grad()` into one contiguous gradient buffer, so zeroing, clipping and the RMSprop step are a
// handful of whole-buffer operations instead of several per tensor (PPO updates minibatches of 8,
// where per-op overhead dominates). The arithmetic is PyTorch's RMSprop (no momentum, not
// centred): v ← αv + (1−α)g²; θ ← θ − lr·g / (√v + eps). The global norm is ‖flat g‖₂ (PyTorch
// stacks per-tensor norms first; the two agree to rounding).
#ifndef NEUROMOD_RL_FLAT_RMSPROP_H_
#define NEUROMOD_RL_FLAT_RMSPROP_H_

#include <torch/arg.h>
#include <torch/types.h>

#include <vector>

namespace neuromod {
class SpinTeam;
}  // namespace neuromod

namespace torch::serialize {
class OutputArchive;
class InputArchive;
}  // namespace torch::serialize

namespace neuromod::rl {

struct RmspropOptions {
  TORCH_ARG(double, lr) = 1.5e-4;
  TORCH_ARG(double, alpha) = 0.99;
  TORCH_ARG(double, eps) = 1e-8;
};

class FlatRmsprop {
 public:
  FlatRmsprop(std::vector<torch::Tensor> params, RmspropOptions options);

  // Splits zeroing, clipping and the step over `team` (element ranges; the same bits as one
  // thread). The gradient norm stays on the calling thread: its eight partial sums run over the
  // whole buffer in order. nullptr: the calling thread alone.
  void SetTeam(SpinTeam* team) { team_ = team; }

  // Sets every gradient to zero (the buffers stay bound for in-place accumulation).
  void ZeroGrad();
  // Global L2 norm of the gradients; scales them to `max_norm` if larger (PyTorch's
  // clip_grad_norm_: coefficient max_norm / (norm + 1e-6)). Returns the norm before clipping.
  double ClipGradNorm(double max_norm);
  // The same with the norm already computed by GradNorm().
  void ClipGradNorm(double max_norm, double norm);
  // ‖flat g‖₂.
  double GradNorm() const;
  void Step();
  // Bumps every parameter's version counter. Writes through the flat buffer do not (the
  // parameters are not views of it), and caches keyed on `_version()` (the masked layers'
  // effective weights) must see them: Step() calls this; so must anyone else writing `flat_params`.
  void MarkParamsModified();
  // True if every gradient still lives in the flat buffer (autograd accumulated in place).
  bool GradientsBound() const;

  // Takes over the running averages of parameters this optimiser shares with `other`.
  void InheritState(const FlatRmsprop& other);

  const std::vector<torch::Tensor>& params() const { return params_; }
  const torch::Tensor& flat_params() const { return flat_; }
  const torch::Tensor& flat_grad() const { return flat_grad_; }
  torch::Tensor& square_avg() { return square_avg_; }
  const RmspropOptions& options() const { return options_; }

  void Save(torch::serialize::OutputArchive& archive) const;
  void Load(torch::serialize::InputArchive& archive);

 private:
  std::vector<torch::Tensor> params_;
  std::vector<int64_t> offsets_;
  RmspropOptions options_;
  torch::Tensor flat_;
  torch::Tensor flat_grad_;
  torch::Tensor square_avg_;
  SpinTeam* team_ = nullptr;
};

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_FLAT_RMSPROP_H_
