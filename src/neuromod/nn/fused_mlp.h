// Hand-differentiated forward and backward of a ReLU MLP with linear heads on its last hidden
// layer — the actor-critic shape of thesis §5.9.3 / Table 5.16 (trunk 200-200-200, a policy and a
// value head) — over BLAS, for the tiny minibatches (8 samples) of the reference PPO, where
// LibTorch's per-op overhead, not arithmetic, dominates.
//
// What a layer's weight is and where its gradient goes is the layer's business (`FusedLayer`):
// a plain parameter with a bias (`DenseFusedLayer`, PPO/EWC/STE), or a masked backbone
// W ⊙ g(S_eff) whose gradient flows straight through to the scores (nn/fused_masked_mlp.h). The
// driver does the rest: per layer y = x·Wᵀ (+ b) (GEMM), ReLU on the trunk; backward
// ∂L/∂W = dYᵀ·x, ∂L/∂b = Σ_rows dY, ∂L/∂x = dY·W (GEMMs: nn/small_matmul.h for batches of up to
// 32 rows, BLAS above). Buffers grow to the largest batch seen and are then reused (no allocation
// per call after the first).
//
// With a team of threads (SetTeam, core/spin_team.h) the small-batch passes are split: each trunk
// layer's forward by output columns, its weight gradient by output rows and its input gradient by
// input columns, every member writing a fixed part with the same arithmetic as the one-thread
// call, so the results are the same bits whatever the team's size. The heads (a few outputs) and
// the element-wise glue stay on the calling thread.
#ifndef NEUROMOD_NN_FUSED_MLP_H_
#define NEUROMOD_NN_FUSED_MLP_H_

#include <ATen/core/Tensor.h>

#include <cstdint>
#include <span>
#include <vector>

namespace neuromod {
class SpinTeam;
}  // namespace neuromod

namespace neuromod::nn {

// One linear layer y = x·Wᵀ (+ b), W [out, in] row-major, as FusedMlp sees it.
class FusedLayer {
 public:
  FusedLayer(int64_t out, int64_t in) : out_(out), in_(in) {}
  virtual ~FusedLayer() = default;
  int64_t out() const { return out_; }
  int64_t in() const { return in_; }

  // W for the coming forward (a subclass may rebuild a cache here).
  virtual const float* Weight() = 0;
  // b [out], or nullptr for a bias-free layer.
  virtual const float* Bias() { return nullptr; }

  // Where the backward writes ∂L/∂W [out, in] (added to it when `accumulate`, else overwriting
  // it) and adds ∂L/∂b [out] (nullptr: no bias).
  struct GradientTarget {
    float* weight = nullptr;
    bool accumulate = false;
    float* bias = nullptr;
  };
  virtual GradientTarget Gradients() = 0;
  // Called once the backward has written this layer's target.
  virtual void GradientsWritten() {}
  // The backward's step for this layer's parameters, given its output gradient dy [batch, out]
  // and input x [batch, in]: by default ∂L/∂W = dyᵀ·x and ∂L/∂b = Σ_rows dy into Gradients(),
  // then GradientsWritten(). A layer may fold its own chain rule into this pass instead.
  virtual void AccumulateGradients(const float* dy, const float* x, int64_t batch);

  // The team path (batches of at most small_matmul::kMaxRows rows). PrepareWeight: Weight()'s
  // cache rebuilt with the team's help (default: nothing to rebuild). BeginGradients (calling
  // thread), then AccumulateGradientRows on every member for its rows [o_begin, o_end) of the
  // parameter gradient, then FinishGradients (calling thread, may use the team) — together the
  // same bits as AccumulateGradients.
  virtual void PrepareWeight(SpinTeam& team) { (void)team; }
  virtual void BeginGradients(int members);
  virtual void AccumulateGradientRows(const float* dy, const float* x, int64_t batch,
                                      int64_t o_begin, int64_t o_end, int member);
  virtual void FinishGradients(SpinTeam& team) {
    (void)team;
    GradientsWritten();
  }

 private:
  int64_t out_, in_;
  GradientTarget rows_target_;  // Gradients() as BeginGradients saw it
};

// A plain linear layer over a weight [out, in] and a bias [out] (float32, contiguous). Gradients
// are added to their `.grad()` buffers, which must exist (FlatRmsprop binds them). The tensors'
// data are read at every call, so re-pointed or reloaded storages are followed.
class DenseFusedLayer : public FusedLayer {
 public:
  // Keeps handles to the tensors (sharing their TensorImpl, so `set_` on them is followed).
  DenseFusedLayer(const at::Tensor& weight, const at::Tensor& bias);
  const float* Weight() override;
  const float* Bias() override;
  GradientTarget Gradients() override;

 private:
  at::Tensor weight_, bias_;
};

class FusedMlp {
 public:
  // `trunk` layers (ReLU after each) feed every one of `heads`. The layers must outlive this.
  FusedMlp(std::vector<FusedLayer*> trunk, std::vector<FusedLayer*> heads);
  // Swaps the heads (multi-head networks select one set per task); same count, input = hidden.
  void SetHeads(std::vector<FusedLayer*> heads);
  // Splits the small-batch passes over `team` (nullptr or a team of one: the calling thread
  // alone). The team must outlive its use here.
  void SetTeam(SpinTeam* team) { team_ = team; }

  // x: [batch, in] row-major; head_outputs[h]: [batch, out_h]. Keeps the activations for
  // Backward.
  void Forward(const float* x, int64_t batch, std::span<float* const> head_outputs);
  // Writes the gradient of the last Forward's loss, given ∂L/∂(head h output) [batch, out_h],
  // into each layer's gradient target.
  void Backward(std::span<const float* const> head_output_grads);

 private:
  void CheckHeads(const std::vector<FusedLayer*>& heads) const;
  // y = x·Wᵀ (+ b) for `batch` rows.
  void Linear(FusedLayer& layer, const float* x, int64_t batch, float* y);
  // dx = dy·W, or dx += dy·W when `accumulate`.
  void InputGradient(FusedLayer& layer, const float* dy, int64_t batch, bool accumulate, float* dx);
  bool UseTeam(int64_t batch) const;
  void ForwardTeam(int64_t batch, std::span<float* const> head_outputs);
  void BackwardTrunkTeam();  // the trunk's backward over the team (heads already done)

  std::vector<FusedLayer*> trunk_;
  std::vector<FusedLayer*> heads_;
  int64_t batch_ = 0;
  std::vector<float> input_;                     // x of the last Forward
  std::vector<std::vector<float>> activations_;  // per trunk layer, after ReLU
  std::vector<float> grad_hidden_, grad_hidden_next_;
  SpinTeam* team_ = nullptr;
};

}  // namespace neuromod::nn

#endif  // NEUROMOD_NN_FUSED_MLP_H_
