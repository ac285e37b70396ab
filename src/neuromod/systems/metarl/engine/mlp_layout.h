// The meta-RL policy networks of thesis Ch. 4 (§4.4, §4.5.1, Table 4.1, §4.6.3) as a torch-free
// description: sizes, the flat parameter layout shared by the LibTorch module (policy.h) and the
// hand-differentiated engine (mlp_engine.h), parameter counts and the size-matched controls.
//
// Reference (dlpbc/nm-metarl e90252a, `policies/normal_mlp.py`, `categorical_mlp.py`): the input
// of hidden layer 1 is [observation, context] (CAVIA's context vector, concatenated after the
// observation, fed to layer 1 only); the hidden layers are ReLU linear layers (SPN) or NMLinear
// layers (NPN, every hidden layer); the output layer is a plain linear layer giving logits
// (categorical) or the Gaussian mean, with a learned state-independent log-std (`sigma`,
// initialised to log 1 = 0, clamped at log 1e-6 before use).
//
// Flat layout, in this order: per hidden layer W_s [out, in], b_s, and for NM layers W_g [nm, in],
// b_g, W_m [out, nm], b_m; then the output W_o [A, H], b_o; then the log-std [A] (Gaussian). The
// names are the reference's state-dict names.
#ifndef NEUROMOD_SYSTEMS_METARL_ENGINE_MLP_LAYOUT_H_
#define NEUROMOD_SYSTEMS_METARL_ENGINE_MLP_LAYOUT_H_

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "neuromod/nn/nm_gate.h"

namespace neuromod::metarl {

enum class HeadKind { kCategorical, kGaussian };

struct MlpSpec {
  int64_t obs_dim = 0;
  int64_t context_dim = 0;  // CAVIA's context parameters; 0 for MAML
  std::vector<int64_t> hidden{100, 100};
  int64_t nm_size = 0;  // > 0: every hidden layer is neuromodulated with this many modulators
  nn::NMGate gate = nn::NMGate::kHard;
  nn::HardGateGradient hard_gradient = nn::HardGateGradient::kZero;
  HeadKind head = HeadKind::kCategorical;
  int64_t action_dim = 0;  // categorical: number of actions; Gaussian: action dimensions
  double init_log_std = 0.0;
  double min_log_std = std::log(1e-6);

  bool neuromodulated() const { return nm_size > 0; }
  int64_t input_dim() const { return obs_dim + context_dim; }
};

struct HiddenLayerLayout {
  int64_t in = 0, out = 0, nm = 0;
  int64_t std_weight = 0, std_bias = 0;  // offsets into the flat vector
  int64_t in_nm_weight = -1, in_nm_bias = -1, out_nm_weight = -1, out_nm_bias = -1;
};

struct ParameterSlot {
  std::string name;
  int64_t offset = 0;
  std::vector<int64_t> shape;
  int64_t numel() const;
};

class MlpLayout {
 public:
  explicit MlpLayout(MlpSpec spec);

  const MlpSpec& spec() const { return spec_; }
  int64_t size() const { return size_; }
  const std::vector<HiddenLayerLayout>& hidden() const { return hidden_; }
  int64_t output_weight() const { return output_weight_; }
  int64_t output_bias() const { return output_bias_; }
  int64_t log_std() const { return log_std_; }  // -1 for categorical heads
  int64_t out_dim() const { return spec_.action_dim; }
  // Every parameter tensor with its reference name, in layout order.
  const std::vector<ParameterSlot>& slots() const { return slots_; }

 private:
  void Add(std::string name, std::vector<int64_t> shape, int64_t* offset);

  MlpSpec spec_;
  std::vector<HiddenLayerLayout> hidden_;
  int64_t output_weight_ = 0, output_bias_ = 0, log_std_ = -1;
  int64_t size_ = 0;
  std::vector<ParameterSlot> slots_;
};

// Number of parameters of a network (= MlpLayout(spec).size()).
int64_t ParameterCount(const MlpSpec& spec);

// The policies of the thesis: `spn` (standard), `npn` (neuromodulated), and the controls of
// §4.6.3 sized to match the NPN's parameter count — `spn-wide` (same depth, the smallest hidden
// size whose count is at least the NPN's: 647 for CT-graph d4, the reference's
// `train_ctgraphd4_baseline_larger_model.sh`) and `spn-deep` (one more hidden layer, the smallest
// uniform hidden size whose count is at least the NPN's; the reference has no script for it).
enum class PolicyKind { kSpn, kNpn, kSpnWide, kSpnDeep };
PolicyKind ParsePolicyKind(std::string_view name);  // UsageError names the allowed values
std::string PolicyKindName(PolicyKind kind);
// `npn` is the neuromodulated network described by `base` (base.nm_size > 0); the others derive
// from it as above.
MlpSpec ResolvePolicy(PolicyKind kind, const MlpSpec& base);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_ENGINE_MLP_LAYOUT_H_
