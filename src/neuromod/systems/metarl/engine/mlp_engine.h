// Hand-differentiated forward, backward and forward-mode tangents of the meta-RL policy networks
// (mlp_layout.h) over BLAS, for CAVIA's and MAML's second-order meta-gradient and the exact
// Hessian-vector products of TRPO (thesis §4.3.2, §4.5.1; reference: cavia's `metalearner.py`,
// which gets them from PyTorch's double backpropagation, re-running the whole inner adaptation for
// every product).
//
// The engine works on a chunk of rows (one task's packed valid steps, or a sampling batch) at one
// parameter point: a flat θ in the layout and one context vector c for the chunk (layer 1 sees
// [obs, c], so c acts as a per-chunk bias W_c c). Four operations:
//   Forward          activations (kept in `MlpActivations`) and the head outputs o;
//   Backward         given ∂L/∂o: ∂L/∂θ (added into a flat gradient) and ∂L/∂c;
//   TangentForward   the directional derivative ∂o of o along (∂θ, ∂c) (Pearlmutter's R-op);
//   TangentBackward  the directional derivative of Backward's results along (∂θ, ∂c), given the
//                    tangent of ∂L/∂o — forward-over-reverse, i.e. exact Hessian–vector products.
// With these, D_u ∇_θ L (mixed second derivatives), D_v ∇_c L and D_v ∇_θ L are each one
// TangentForward + TangentBackward, which is what the second-order inner step needs.
//
// Layer maths (x the layer input, ReLU'(0) = 0 as in PyTorch):
//   plain  a = W x + b, y = ReLU(a)
//   NM     a = W_s x + b_s, h = ReLU(W_g x + b_g), s = tanh(W_m h + b_m), g = s (soft) or
//          sign(s) with sign(0) = 1 (hard), y = ReLU(a ⊙ g)
// With the hard gate's zero gradient (nn/nm_gate.h) derivatives treat g as a constant; soft and
// straight-through differentiate through s (ds/du = 1 − s²). The Gaussian log-std is not part of
// the network; the head (policy_head.h) handles it.
//
// Buffers grow to the largest chunk seen and are reused: nothing is allocated in steady state.
// Single-threaded (one engine per run), row-major float32, GEMMs through nn/blas.h.
#ifndef NEUROMOD_SYSTEMS_METARL_ENGINE_MLP_ENGINE_H_
#define NEUROMOD_SYSTEMS_METARL_ENGINE_MLP_ENGINE_H_

#include <cstdint>
#include <vector>

#include "neuromod/systems/metarl/engine/mlp_layout.h"

namespace neuromod::metarl {

// What Forward keeps for one chunk (and Backward's deltas, for TangentBackward).
struct MlpActivations {
  struct Layer {
    std::vector<float> a;        // NM: W_s x + b_s (kept when the gate is differentiable)
    std::vector<float> y;        // layer output
    std::vector<float> h;        // NM: modulators ReLU(W_g x + b_g)
    std::vector<float> s;        // NM: tanh(W_m h + b_m) (differentiable gates)
    std::vector<float> g;        // NM: the gate as applied
    std::vector<float> delta;    // ∂L/∂a, kept by Backward
    std::vector<float> delta_z;  // NM with a differentiable gate: ∂L/∂(a ⊙ g)
  };
  int64_t rows = 0;
  const float* obs = nullptr;  // the chunk's observations (not owned; must outlive the chunk)
  const float* context = nullptr;
  std::vector<Layer> layers;
  std::vector<float> out;    // head outputs [rows, A]
  std::vector<float> d_out;  // the ∂L/∂o Backward was given (kept for TangentBackward)
  bool has_deltas = false;
};

// Forward-mode tangents of one chunk.
struct MlpTangents {
  struct Layer {
    std::vector<float> da, dy, dh, ds;  // ∂a, ∂y, and for differentiable NM gates ∂h, ∂s
  };
  std::vector<Layer> layers;
  std::vector<float> out;  // ∂o [rows, A]
};

class MlpEngine {
 public:
  explicit MlpEngine(const MlpLayout& layout);
  const MlpLayout& layout() const { return layout_; }

  // obs [rows, obs_dim]; context [context_dim] (null when context_dim = 0). `obs` and `context`
  // must stay valid while `act` is used.
  void Forward(const float* theta, const float* context, const float* obs, int64_t rows,
               MlpActivations& act);
  // Row groups sharing θ but each with its own context: rows [group_end[i−1], group_end[i]) use
  // contexts + i·context_dim. Outputs only (for sampling); the activations are scratch.
  void ForwardGroups(const float* theta, const float* contexts,
                     const std::vector<int64_t>& group_end, const float* obs, int64_t rows,
                     MlpActivations& act);
  // d_out = ∂L/∂o [rows, A]. Adds ∂L/∂θ into grad_theta (skipped when null; the head's log-std
  // entry is untouched) and writes ∂L/∂c into grad_context (when not null). With keep_deltas it
  // keeps d_out and the deltas in `act` for TangentBackward. `grad_context_rows` [rows,
  // context_dim] (when not null) receives every row's own ∂L/∂c (they sum to grad_context): the
  // inner gradients of several tasks whose rows share one context, from one pass.
  void Backward(const float* theta, MlpActivations& act, const float* d_out, float* grad_theta,
                float* grad_context, bool keep_deltas = true, float* grad_context_rows = nullptr);
  // ∂o along (d_theta, d_context), either null for zero. Keeps the layer tangents in `tan`.
  // `d_context_rows` [rows, context_dim] (null: none) adds a per-row context direction on top of
  // d_context (the rows of several tasks that share one context, each with its own direction).
  void TangentForward(const float* theta, const MlpActivations& act, const float* d_theta,
                      const float* d_context, MlpTangents& tan,
                      const float* d_context_rows = nullptr);
  // The tangent of Backward along the direction of the last TangentForward, given dd_out (the
  // tangent of the d_out Backward was given): adds ∂(∂L/∂θ) into dgrad_theta (when not null) and
  // writes ∂(∂L/∂c) into dgrad_context (when not null). Requires Backward on `act` first.
  // `d_context_rows` must be the per-row direction the TangentForward had; `dgrad_context_rows`
  // [rows, context_dim] (when not null) receives every row's own ∂(∂L/∂c) (they sum to
  // dgrad_context).
  void TangentBackward(const float* theta, const MlpActivations& act, const MlpTangents& tan,
                       const float* dd_out, const float* d_theta, const float* d_context,
                       float* dgrad_theta, float* dgrad_context,
                       const float* d_context_rows = nullptr, float* dgrad_context_rows = nullptr);

  // Matrix multiplies of one Forward over `rows` rows (for the benchmark's floor).
  int64_t ForwardMultiplyAdds(int64_t rows) const;

 private:
  void EnsureLayers(MlpActivations& act) const;
  void EnsureLayers(MlpTangents& tan) const;
  // Layer l's input (obs for l = 0) and its row length.
  const float* Input(const MlpActivations& act, size_t l) const;
  int64_t InputWidth(size_t l) const;

  MlpLayout layout_;
  bool differentiable_gate_;
  // Scratch (grown, reused).
  std::vector<float> delta_y_, delta_y_next_, column_sums_, bias_;
  std::vector<float> nm_delta_u_, nm_delta_q_, nm_scratch_;
  std::vector<float> tangent_y_, tangent_y_next_, tangent_scratch_, tangent_scratch2_;
};

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_ENGINE_MLP_ENGINE_H_
