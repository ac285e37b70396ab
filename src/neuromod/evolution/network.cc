#include "neuromod/evolution/network.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "neuromod/core/error.h"

// One AVX2 clone of the pass kernels next to the baseline one (as core/vector_math.cc).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define NEUROMOD_CLONES __attribute__((target_clones("avx2", "default")))
#define NEUROMOD_INLINE __attribute__((always_inline)) inline
#else
#define NEUROMOD_CLONES
#define NEUROMOD_INLINE inline
#endif

// The 32-byte vector helpers below are always inlined into their callers, so the ABI note GCC
// gives for passing them in the baseline (non-AVX) clone does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace neuromod::evolution {
namespace {

constexpr int kLanes = 8;

// Eight floats (GCC vector extensions: one AVX register in the AVX2 clone, two SSE registers in
// the baseline one; the same IEEE operations either way).
using V8f = float __attribute__((vector_size(32)));
using V8i = int32_t __attribute__((vector_size(32)));

NEUROMOD_INLINE V8f Splat(float x) { return V8f{} + x; }
NEUROMOD_INLINE V8f Load(const float* p) {
  V8f v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
NEUROMOD_INLINE void Store(float* p, V8f v) { std::memcpy(p, &v, sizeof(v)); }

// tanh of eight floats without branches: |x| < 0.5 by the odd Taylor series to x¹⁵ (truncation
// error below 1e-8 relative), otherwise (1 − e)/(1 + e) with e = exp(−2|x|), exp by Cody–Waite
// range reduction to |r| ≤ ln2/2 and a degree-7 Taylor polynomial; |x| is capped at 9 (tanh 9
// rounds to 1 in float). The sign is copied back from x.
NEUROMOD_INLINE V8f TanhV(V8f x) {
  const V8i bits = std::bit_cast<V8i>(x);
  const V8i sign = bits & static_cast<int32_t>(0x80000000u);
  V8f t = std::bit_cast<V8f>(bits & 0x7fffffff);
  t = t < 9.0f ? t : Splat(9.0f);
  const V8f t2 = t * t;
  V8f p = Splat(-929569.0f / 638512875.0f);
  p = p * t2 + 21844.0f / 6081075.0f;
  p = p * t2 - 1382.0f / 155925.0f;
  p = p * t2 + 62.0f / 2835.0f;
  p = p * t2 - 17.0f / 315.0f;
  p = p * t2 + 2.0f / 15.0f;
  p = p * t2 - 1.0f / 3.0f;
  const V8f small = t + t * t2 * p;

  const V8f y = -2.0f * t;                                                      // in [−18, 0]
  const V8i n = __builtin_convertvector(y * 1.44269504088896341f - 0.5f, V8i);  // round(y/ln2)
  const V8f nf = __builtin_convertvector(n, V8f);
  V8f r = y - nf * 0.693145751953125f;  // ln2, high part
  r = r - nf * 1.428606765330187e-06f;  // ln2, low part
  V8f q = Splat(1.0f / 5040.0f);
  q = q * r + 1.0f / 720.0f;
  q = q * r + 1.0f / 120.0f;
  q = q * r + 1.0f / 24.0f;
  q = q * r + 1.0f / 6.0f;
  q = q * r + 0.5f;
  q = q * r + 1.0f;
  q = q * r + 1.0f;
  const V8f e = q * std::bit_cast<V8f>((n + 127) << 23);
  const V8f large = (1.0f - e) / (1.0f + e);
  const V8f result = t < 0.5f ? small : large;
  return std::bit_cast<V8f>(std::bit_cast<V8i>(result) | sign);
}

struct KernelArgs {
  int num_inputs;
  int rows;
  int stride;
  const float* standard_source;
  const float* modulatory_source;
  const float* active;
  float a, b, c, d, eta;
  bool plastic;
  float* weights;
  float* outputs;       // stride: o_prev in, o_new out
  float* modulation;    // stride
  float* x_standard;    // rows scratch: noisy source values through standard sources
  float* x_modulatory;  // rows scratch: ... through modulatory sources
  float* pre;           // rows scratch: noise-free presynaptic values
};

// The pass in blocks of kLanes target columns: the accumulators of a block are registers, and
// every source row contributes one broadcast multiply-add per block.
template <int kBlocks>
NEUROMOD_INLINE void PassKernel(const KernelArgs& k, const float* inputs, const float* noise) {
  const int blocks = kBlocks > 0 ? kBlocks : k.stride / kLanes;
  const int stride = blocks * kLanes;
  const int n_in = k.num_inputs;
  const int rows = k.rows;
  float* __restrict xs = k.x_standard;
  float* __restrict xm = k.x_modulatory;
  float* __restrict pre = k.pre;
  float* __restrict o = k.outputs;
  // Source values: [input, 1, o_prev] + noise, split by source type; noise-free copies for the
  // Hebbian term (its non-input part is replaced by o_new below).
  for (int j = 0; j < n_in; ++j) pre[j] = inputs[j];
  pre[n_in] = 1.0f;
  for (int j = n_in + 1; j < rows; ++j) pre[j] = o[j - n_in - 1];
  for (int j = 0; j < rows; ++j) {
    const float x = pre[j] + noise[j];
    xs[j] = x * k.standard_source[j];
    xm[j] = x * k.modulatory_source[j];
  }
  for (int blk = 0; blk < blocks; ++blk) {
    V8f acc_std{}, acc_mod{};
    const float* w = k.weights + blk * kLanes;
    for (int j = 0; j < rows; ++j) {
      const V8f row = Load(w + static_cast<ptrdiff_t>(j) * stride);
      acc_std += xs[j] * row;
      acc_mod += xm[j] * row;
    }
    Store(o + blk * kLanes, TanhV(acc_std * 0.5f));
    if (k.plastic) Store(k.modulation + blk * kLanes, TanhV(acc_mod * 0.5f));
  }
  if (!k.plastic) return;
  for (int j = n_in + 1; j < rows; ++j) pre[j] = o[j - n_in - 1];
  // ΔW_ji = mod_i·η·(A·p_j·o_i + B·p_j + C·o_i + D) = p_j·u_i + v_i for standard sources j.
  for (int blk = 0; blk < blocks; ++blk) {
    const V8f out = Load(o + blk * kLanes);
    const V8f mod = Load(k.modulation + blk * kLanes);
    const V8f u = mod * k.eta * (k.a * out + k.b);
    const V8f v = mod * k.eta * (k.c * out + k.d);
    for (int j = 0; j < rows; ++j) {
      if (k.standard_source[j] == 0.0f) continue;  // modulatory neurons' outgoing links are fixed
      const ptrdiff_t at = static_cast<ptrdiff_t>(j) * stride + blk * kLanes;
      V8f w = Load(k.weights + at) + (pre[j] * u + v);
      w = w < -10.0f ? Splat(-10.0f) : w;
      w = w > 10.0f ? Splat(10.0f) : w;
      Store(k.weights + at, w * Load(k.active + at));
    }
  }
}

NEUROMOD_CLONES void PassOneBlock(const KernelArgs& k, const float* in, const float* noise) {
  PassKernel<1>(k, in, noise);
}
NEUROMOD_CLONES void PassTwoBlocks(const KernelArgs& k, const float* in, const float* noise) {
  PassKernel<2>(k, in, noise);
}
NEUROMOD_CLONES void PassAnyBlocks(const KernelArgs& k, const float* in, const float* noise) {
  PassKernel<0>(k, in, noise);
}

}  // namespace

float Tanh(float x) { return TanhV(Splat(x))[0]; }

float PhenotypeWeight(double gene) {
  const auto w = static_cast<float>(kMaxWeight * (gene * gene * gene));
  return (w > -kWeightCut && w < kWeightCut) ? 0.0f : w;
}

float RuleCoefficient(double gene) {
  // The reference's rule genes are a float32 array, cubed in float32 (numpy's powf loop), and
  // compared with ±0.01 in float32.
  const float c = std::pow(static_cast<float>(gene), 3.0f);
  constexpr auto kCut = static_cast<float>(kRuleCut);
  return (c > -kCut && c < kCut) ? 0.0f : c;
}

float LearningRate(double gene) {
  // A float32 scalar raised to the power 3 is a float64 in numpy; 100·that, stored as float32.
  const double g = static_cast<float>(gene);
  const auto eta = static_cast<float>(kMaxLearningRate * std::pow(g, 3.0));
  return std::clamp(eta, static_cast<float>(-kMaxLearningRate),
                    static_cast<float>(kMaxLearningRate));
}

Phenotype MakePhenotype(const Genome& genome, bool plasticity) {
  Phenotype p;
  p.num_inputs = genome.num_inputs;
  p.rows = genome.rows();
  p.targets = genome.targets();
  p.num_outputs = genome.num_outputs;
  p.stride = (p.targets + kLanes - 1) / kLanes * kLanes;
  const auto cells = static_cast<size_t>(p.rows) * static_cast<size_t>(p.stride);
  p.weights.assign(cells, 0.0f);
  p.active.assign(cells, 0.0f);
  for (int r = 0; r < p.rows; ++r) {
    for (int c = 0; c < p.targets; ++c) {
      float w = PhenotypeWeight(genome.weight(r, c));
      // With several outputs the reference zeroes output→output links (non-competing outputs).
      if (p.num_outputs > 1 && r >= genome.input_rows() &&
          r < genome.input_rows() + p.num_outputs && c < p.num_outputs) {
        w = 0.0f;
      }
      const size_t at =
          static_cast<size_t>(r) * static_cast<size_t>(p.stride) + static_cast<size_t>(c);
      p.weights[at] = w;
      p.active[at] = w != 0.0f ? 1.0f : 0.0f;
    }
  }
  p.standard_source.resize(static_cast<size_t>(p.rows));
  p.modulatory_source.resize(static_cast<size_t>(p.rows));
  for (int r = 0; r < p.rows; ++r) {
    const bool standard = genome.types[static_cast<size_t>(r)] == NeuronType::kStandard;
    p.standard_source[static_cast<size_t>(r)] = standard ? 1.0f : 0.0f;
    p.modulatory_source[static_cast<size_t>(r)] = standard ? 0.0f : 1.0f;
  }
  p.a = RuleCoefficient(genome.rule[kRuleA]);
  p.b = RuleCoefficient(genome.rule[kRuleB]);
  p.c = RuleCoefficient(genome.rule[kRuleC]);
  p.d = RuleCoefficient(genome.rule[kRuleD]);
  p.eta = LearningRate(genome.rule[kRuleEta]);
  p.plastic = plasticity && genome.CountType(NeuronType::kModulatory) > 0;
  return p;
}

Network::Network(int max_rows, Precision precision) : precision_(precision) {
  Reserve(max_rows, (max_rows + kLanes - 1) / kLanes * kLanes);
}

void Network::Reserve(int rows, int stride) {
  const auto cells = static_cast<size_t>(rows) * static_cast<size_t>(stride);
  if (weights_.size() < cells) weights_.resize(cells);
  if (outputs_.size() < static_cast<size_t>(stride)) {
    outputs_.resize(static_cast<size_t>(stride));
    modulation_.resize(static_cast<size_t>(stride));
  }
  if (noise_.size() < static_cast<size_t>(rows) + 1) {
    noise_.resize(static_cast<size_t>(rows) + 1);
    scratch_.resize(3 * static_cast<size_t>(rows));
  }
  if (precision_ == Precision::kReference) {
    if (outputs_d_.size() < static_cast<size_t>(stride)) {
      outputs_d_.resize(static_cast<size_t>(stride));
      modulation_d_.resize(static_cast<size_t>(stride));
    }
    if (noise_d_.size() < static_cast<size_t>(rows) + 1) {
      noise_d_.resize(static_cast<size_t>(rows) + 1);
      pre_d_.resize(static_cast<size_t>(rows));
      x_d_.resize(static_cast<size_t>(rows));
    }
  }
}

void Network::Reset(const Phenotype& phenotype) {
  p_ = &phenotype;
  Reserve(phenotype.rows, phenotype.stride);
  std::copy(phenotype.weights.begin(), phenotype.weights.end(), weights_.begin());
  std::fill(outputs_.begin(), outputs_.end(), 0.0f);
  std::fill(modulation_.begin(), modulation_.end(), 0.0f);
  std::fill(outputs_d_.begin(), outputs_d_.end(), 0.0);
  std::fill(modulation_d_.begin(), modulation_d_.end(), 0.0);
}

void Network::Pass(const float* inputs, const float* noise) {
  NEUROMOD_CHECK(p_ != nullptr, "Network::Pass before Reset");
  const Phenotype& p = *p_;
  if (precision_ == Precision::kReference) {
    for (int j = 0; j < p.rows; ++j) noise_d_[static_cast<size_t>(j)] = noise[j];
    PassReference(inputs, noise_d_.data());
    return;
  }
  const size_t rows = static_cast<size_t>(p.rows);
  const KernelArgs k{p.num_inputs,
                     p.rows,
                     p.stride,
                     p.standard_source.data(),
                     p.modulatory_source.data(),
                     p.active.data(),
                     p.a,
                     p.b,
                     p.c,
                     p.d,
                     p.eta,
                     p.plastic,
                     weights_.data(),
                     outputs_.data(),
                     modulation_.data(),
                     scratch_.data(),
                     scratch_.data() + rows,
                     scratch_.data() + 2 * rows};
  if (p.stride == kLanes) {
    PassOneBlock(k, inputs, noise);
  } else if (p.stride == 2 * kLanes) {
    PassTwoBlocks(k, inputs, noise);
  } else {
    PassAnyBlocks(k, inputs, noise);
  }
}

double Network::Step(const float* inputs, int passes, float noise, Rng& rng) {
  const int rows = p_->rows;
  for (int i = 0; i < passes; ++i) {
    FillUniformNoise(rng, noise, noise_.data(), rows);
    Pass(inputs, noise_.data());
  }
  float output_noise;
  FillUniformNoise(rng, noise, &output_noise, 1);
  if (precision_ == Precision::kReference) return outputs_d_[0] + static_cast<double>(output_noise);
  return static_cast<double>(outputs_[0] + output_noise);
}

double Network::Step(const float* inputs, int passes, NoiseSource& noise) {
  NEUROMOD_CHECK(p_ != nullptr, "Network::Step before Reset");
  const int rows = p_->rows;
  if (noise_d_.size() < static_cast<size_t>(rows) + 1)
    noise_d_.resize(static_cast<size_t>(rows) + 1);
  for (int i = 0; i < passes; ++i) {
    noise.Fill(noise_d_.data(), rows);
    if (precision_ == Precision::kReference) {
      PassReference(inputs, noise_d_.data());
    } else {
      for (int j = 0; j < rows; ++j)
        noise_[static_cast<size_t>(j)] = static_cast<float>(noise_d_[static_cast<size_t>(j)]);
      Pass(inputs, noise_.data());
    }
  }
  double output_noise;
  noise.Fill(&output_noise, 1);
  if (precision_ == Precision::kReference) return outputs_d_[0] + output_noise;
  return static_cast<double>(outputs_[0] + static_cast<float>(output_noise));
}

// The reference's forward_pass and update_weights (core/agent.py, class Agent) in float64 with
// float32 weight storage: x = [input, 1, o_prev] + noise; a_i = Σ_std W_ji·x_j, m_i = Σ_mod
// W_ji·x_j; o = tanh(a/2); if plastic: mod = tanh(m/2), p = [input, 1, o_new], Δ_ji =
// mod_i·(η·(((A·(p_j·o_i)) + B·p_j) + C·o_i) + D)) for standard rows j, W_ji = float32(W_ji + Δ_ji)
// clipped to ±10, absent links back to 0.
void Network::PassReference(const float* inputs, const double* noise) {
  const Phenotype& p = *p_;
  const int n_in = p.num_inputs, rows = p.rows, targets = p.targets;
  const auto stride = static_cast<size_t>(p.stride);
  double* pre = pre_d_.data();
  double* x = x_d_.data();
  double* o = outputs_d_.data();
  double* mod = modulation_d_.data();
  for (int j = 0; j < n_in; ++j) pre[j] = static_cast<double>(inputs[j]);
  pre[n_in] = 1.0;
  for (int j = n_in + 1; j < rows; ++j) pre[j] = o[j - n_in - 1];
  for (int j = 0; j < rows; ++j) x[j] = pre[j] + noise[j];
  // Every target reads o_prev (in x) before any o_new is written.
  for (int i = 0; i < targets; ++i) {
    double a = 0.0, m = 0.0;
    for (int j = 0; j < rows; ++j) {
      const double w = weights_[static_cast<size_t>(j) * stride + static_cast<size_t>(i)];
      if (p.standard_source[static_cast<size_t>(j)] != 0.0f) {
        a += x[j] * w;
      } else {
        m += x[j] * w;
      }
    }
    o[i] = std::tanh(a / 2.0);
    mod[i] = p.plastic ? std::tanh(m / 2.0) : 0.0;
  }
  if (p.plastic) {
    for (int j = n_in + 1; j < rows; ++j) pre[j] = o[j - n_in - 1];
    const double A = p.a, B = p.b, C = p.c, D = p.d, eta = p.eta;
    for (int j = 0; j < rows; ++j) {
      if (p.standard_source[static_cast<size_t>(j)] == 0.0f) continue;
      for (int i = 0; i < targets; ++i) {
        const size_t at = static_cast<size_t>(j) * stride + static_cast<size_t>(i);
        const double delta = mod[i] * (eta * ((A * (pre[j] * o[i]) + B * pre[j]) + C * o[i] + D));
        float w = static_cast<float>(static_cast<double>(weights_[at]) + delta);
        w = std::clamp(w, -10.0f, 10.0f);
        weights_[at] = p.active[at] != 0.0f ? w : 0.0f;
      }
    }
  }
  for (int i = 0; i < targets; ++i) {
    outputs_[static_cast<size_t>(i)] = static_cast<float>(o[i]);
    modulation_[static_cast<size_t>(i)] = static_cast<float>(mod[i]);
  }
}

void FillUniformNoise(Rng& rng, float amplitude, float* out, int n) {
  constexpr float kScale = 0x1.0p-24f;
  int i = 0;
  for (; i + 1 < n; i += 2) {
    const uint64_t bits = rng.Next();
    const float u0 = static_cast<float>(bits >> 40) * kScale;
    const float u1 = static_cast<float>((bits >> 8) & 0xFFFFFFu) * kScale;
    out[i] = amplitude * (2.0f * u0 - 1.0f);
    out[i + 1] = amplitude * (2.0f * u1 - 1.0f);
  }
  if (i < n) out[i] = amplitude * (2.0f * static_cast<float>(rng.Next() >> 40) * kScale - 1.0f);
}

}  // namespace neuromod::evolution
