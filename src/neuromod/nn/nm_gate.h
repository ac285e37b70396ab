// The gate of a neuromodulated layer (thesis §4.4.1, Eqs. 4.10–4.11; nm-metarl's `--nm-gate`),
// torch-free so that configs, the hand-differentiated meta-RL engine and the LibTorch layer share
// one definition.
//
// `soft`: the standard neurons' pre-activations are multiplied by g = tanh(W_m·h_m + b_m).
// `hard` (the thesis's "strict" gate, Eq. 4.11): by sign(g) with sign(0) = 1. PyTorch's sign has
// an exactly zero derivative, so in the reference the modulatory weights W_g, W_m and their
// biases receive zero gradient and keep their initial values (dlpbc/nm-metarl e90252a,
// `nm_cavia/rl/policies/normal_mlp.py`); that is the default here (`HardGateGradient::kZero`).
// `kStraightThrough` is the alternative: the forward pass uses the sign, derivatives pass through
// as if the gate were soft (g_st = g + stop_gradient(sign(g) − g)).
#ifndef NEUROMOD_NN_NM_GATE_H_
#define NEUROMOD_NN_NM_GATE_H_

#include <string>
#include <string_view>

namespace neuromod::nn {

enum class NMGate { kSoft, kHard };
enum class HardGateGradient { kZero, kStraightThrough };

// "soft" | "hard"; throws UsageError naming the allowed values otherwise.
NMGate ParseNMGate(std::string_view name);
std::string NMGateName(NMGate gate);
// "zero" | "straight-through".
HardGateGradient ParseHardGateGradient(std::string_view name);
std::string HardGateGradientName(HardGateGradient gradient);

// Whether derivatives flow through the modulatory branch (W_g, W_m and their biases).
inline bool GateIsDifferentiable(NMGate gate, HardGateGradient gradient) {
  return gate == NMGate::kSoft || gradient == HardGateGradient::kStraightThrough;
}

// The hard gate's value for a gate pre-activation u: sign(tanh(u)) with sign(0) = 1. tanh keeps
// the sign of u and maps only ±0 to ±0, so this is 1 for u ≥ 0 (and −0), −1 for u < 0.
inline float HardGateValue(float u) { return u < 0.0f ? -1.0f : 1.0f; }

}  // namespace neuromod::nn

#endif  // NEUROMOD_NN_NM_GATE_H_
