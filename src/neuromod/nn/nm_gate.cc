#include "neuromod/nn/nm_gate.h"

#include "neuromod/core/error.h"

namespace neuromod::nn {

NMGate ParseNMGate(std::string_view name) {
  if (name == "soft") return NMGate::kSoft;
  if (name == "hard") return NMGate::kHard;
  throw UsageError(
      internal::Concat("unknown neuromodulatory gate '", name, "'; allowed: soft, hard"));
}

std::string NMGateName(NMGate gate) { return gate == NMGate::kSoft ? "soft" : "hard"; }

HardGateGradient ParseHardGateGradient(std::string_view name) {
  if (name == "zero") return HardGateGradient::kZero;
  if (name == "straight-through") return HardGateGradient::kStraightThrough;
  throw UsageError(
      internal::Concat("unknown hard-gate gradient '", name, "'; allowed: zero, straight-through"));
}

std::string HardGateGradientName(HardGateGradient gradient) {
  return gradient == HardGateGradient::kZero ? "zero" : "straight-through";
}

}  // namespace neuromod::nn
