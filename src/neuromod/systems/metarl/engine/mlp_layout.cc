#include "neuromod/systems/metarl/engine/mlp_layout.h"

#include "neuromod/core/error.h"

namespace neuromod::metarl {

int64_t ParameterSlot::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

MlpLayout::MlpLayout(MlpSpec spec) : spec_(std::move(spec)) {
  const MlpSpec& s = spec_;
  if (s.obs_dim <= 0 || s.context_dim < 0 || s.action_dim <= 0 || s.nm_size < 0 ||
      s.hidden.empty()) {
    throw UsageError(
        internal::Concat("policy network: obs_dim (", s.obs_dim, ") and action_dim (", s.action_dim,
                         ") must be positive, context_dim (", s.context_dim, ") and nm_size (",
                         s.nm_size, ") non-negative, and there must be at least one hidden layer"));
  }
  int64_t in = s.input_dim();
  for (size_t l = 0; l < s.hidden.size(); ++l) {
    const int64_t out = s.hidden[l];
    if (out <= 0) {
      throw UsageError(internal::Concat("policy network: hidden layer ", l + 1, " has size ", out,
                                        "; sizes must be positive"));
    }
    const std::string prefix = "layer" + std::to_string(l + 1) + ".";
    HiddenLayerLayout h;
    h.in = in;
    h.out = out;
    h.nm = s.nm_size;
    if (s.neuromodulated()) {
      Add(prefix + "std.weight", {out, in}, &h.std_weight);
      Add(prefix + "std.bias", {out}, &h.std_bias);
      Add(prefix + "in_nm.weight", {s.nm_size, in}, &h.in_nm_weight);
      Add(prefix + "in_nm.bias", {s.nm_size}, &h.in_nm_bias);
      Add(prefix + "out_nm.weight", {out, s.nm_size}, &h.out_nm_weight);
      Add(prefix + "out_nm.bias", {out}, &h.out_nm_bias);
    } else {
      Add(prefix + "weight", {out, in}, &h.std_weight);
      Add(prefix + "bias", {out}, &h.std_bias);
    }
    hidden_.push_back(h);
    in = out;
  }
  // The reference names the Gaussian output layer `mu` and the categorical one layer{L+1}.
  const std::string out_name = s.head == HeadKind::kGaussian
                                   ? std::string("mu")
                                   : "layer" + std::to_string(s.hidden.size() + 1);
  Add(out_name + ".weight", {s.action_dim, in}, &output_weight_);
  Add(out_name + ".bias", {s.action_dim}, &output_bias_);
  if (s.head == HeadKind::kGaussian) Add("sigma", {s.action_dim}, &log_std_);
}

void MlpLayout::Add(std::string name, std::vector<int64_t> shape, int64_t* offset) {
  ParameterSlot slot{std::move(name), size_, std::move(shape)};
  *offset = size_;
  size_ += slot.numel();
  slots_.push_back(std::move(slot));
}

int64_t ParameterCount(const MlpSpec& spec) { return MlpLayout(spec).size(); }

PolicyKind ParsePolicyKind(std::string_view name) {
  if (name == "spn") return PolicyKind::kSpn;
  if (name == "npn") return PolicyKind::kNpn;
  if (name == "spn-wide") return PolicyKind::kSpnWide;
  if (name == "spn-deep") return PolicyKind::kSpnDeep;
  throw UsageError(
      internal::Concat("unknown policy '", name, "'; allowed: spn, npn, spn-wide, spn-deep"));
}

std::string PolicyKindName(PolicyKind kind) {
  switch (kind) {
    case PolicyKind::kSpn:
      return "spn";
    case PolicyKind::kNpn:
      return "npn";
    case PolicyKind::kSpnWide:
      return "spn-wide";
    case PolicyKind::kSpnDeep:
      return "spn-deep";
  }
  return "?";
}

namespace {
// The smallest uniform hidden size h >= lowest with ParameterCount >= target for `layers` layers.
int64_t SmallestMatchingWidth(MlpSpec spec, size_t layers, int64_t lowest, int64_t target) {
  spec.nm_size = 0;
  for (int64_t h = std::max<int64_t>(lowest, 1);; ++h) {
    spec.hidden.assign(layers, h);
    if (ParameterCount(spec) >= target) return h;
  }
}
}  // namespace

MlpSpec ResolvePolicy(PolicyKind kind, const MlpSpec& base) {
  MlpSpec spec = base;
  if (kind == PolicyKind::kNpn) {
    if (base.nm_size <= 0) {
      throw UsageError("policy 'npn' needs a positive nm_size (the number of neuromodulators)");
    }
    return spec;
  }
  spec.nm_size = 0;
  if (kind == PolicyKind::kSpn) return spec;
  MlpSpec npn = base;
  if (npn.nm_size <= 0) {
    throw UsageError(internal::Concat("policy '", PolicyKindName(kind),
                                      "' is sized to match the NPN: it needs a positive nm_size"));
  }
  const int64_t target = ParameterCount(npn);
  const size_t depth = base.hidden.size() + (kind == PolicyKind::kSpnDeep ? 1 : 0);
  const int64_t lowest = kind == PolicyKind::kSpnWide ? base.hidden.front() : 1;
  spec.hidden.assign(depth, SmallestMatchingWidth(spec, depth, lowest, target));
  return spec;
}

}  // namespace neuromod::metarl
