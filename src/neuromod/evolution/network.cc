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

namespace neuromod::evolution {
namespace {

constexpr int kLanes = 8;

// tanh in float without branches: |x| < 0.5 by the odd Taylor series to x¹⁵ (truncation error
// below 1e-8 relative), otherwise (1 − e)/(1 + e) with e = exp(−2|x|), exp by Cody–Waite range
// reduction to |r| ≤ ln2/2 and a degree-7 Taylor polynomial; |x| is capped at 9 (tanh 9 rounds
// to 1 in float).
NEUROMOD_INLINE float TanhInline(float x) {
  const float t = std::min(std::fabs(x), 9.0f);
  const float t2 = t * t;
  float p = -929569.0f / 638512875.0f;
  p = p * t2 + 21844.0f / 6081075.0f;
  p = p * t2 - 1382.0f / 155925.0f;
  p = p * t2 + 62.0f / 2835.0f;
  p = p * t2 - 17.0f / 315.0f;
  p = p * t2 + 2.0f / 15.0f;
  p = p * t2 - 1.0f / 3.0f;
  const float small = t + t * t2 * p;

  const float y = -2.0f * t;                                        // in [−18, 0]
  const int n = static_cast<int>(y * 1.44269504088896341f - 0.5f);  // round(y / ln2)
  const float nf = static_cast<float>(n);
  float r = y - nf * 0.693145751953125f;  // ln2, high part
  r = r - nf * 1.428606765330187e-06f;    // ln2, low part
  float q = 1.0f / 5040.0f;
  q = q * r + 1.0f / 720.0f;
  q = q * r + 1.0f / 120.0f;
  q = q * r + 1.0f / 24.0f;
  q = q * r + 1.0f / 6.0f;
  q = q * r + 0.5f;
  q = q * r + 1.0f;
  q = q * r + 1.0f;
  const float e = q * std::bit_cast<float>((n + 127) << 23);
  const float large = (1.0f - e) / (1.0f + e);
  return std::copysign(t < 0.5f ? small : large, x);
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
  float* outputs;     // stride: o_prev in, o_new out
  float* modulation;  // stride
  float* acc_std;     // stride scratch
  float* acc_mod;     // stride scratch
  float* hebb_pre;    // stride scratch (u)
  float* hebb_const;  // stride scratch (v)
};

// S > 0: the stride known at compile time; S == 0: args.stride.
template <int S>
NEUROMOD_INLINE void PassKernel(const KernelArgs& k, const float* inputs, const float* noise) {
  const int stride = S > 0 ? S : k.stride;
  float* __restrict a = k.acc_std;
  float* __restrict m = k.acc_mod;
  float* __restrict o = k.outputs;
  for (int i = 0; i < stride; ++i) a[i] = 0.0f;
  for (int i = 0; i < stride; ++i) m[i] = 0.0f;
  auto accumulate = [&](int row, float value) {
    const float x = value + noise[row];
    const float xs = x * k.standard_source[row];
    const float xm = x * k.modulatory_source[row];
    const float* __restrict w = k.weights + static_cast<ptrdiff_t>(row) * stride;
    for (int i = 0; i < stride; ++i) a[i] += xs * w[i];
    for (int i = 0; i < stride; ++i) m[i] += xm * w[i];
  };
  const int n_in = k.num_inputs;
  for (int j = 0; j < n_in; ++j) accumulate(j, inputs[j]);
  accumulate(n_in, 1.0f);
  for (int j = n_in + 1; j < k.rows; ++j) accumulate(j, o[j - n_in - 1]);
  // Every source has been read: the new outputs replace the previous ones.
  for (int i = 0; i < stride; ++i) o[i] = TanhInline(a[i] * 0.5f);
  if (!k.plastic) return;
  float* __restrict mod = k.modulation;
  float* __restrict u = k.hebb_pre;
  float* __restrict v = k.hebb_const;
  for (int i = 0; i < stride; ++i) mod[i] = TanhInline(m[i] * 0.5f);
  // ΔW_ji = mod_i·η·(A·p_j·o_i + B·p_j + C·o_i + D) = p_j·u_i + v_i.
  for (int i = 0; i < stride; ++i) u[i] = mod[i] * k.eta * (k.a * o[i] + k.b);
  for (int i = 0; i < stride; ++i) v[i] = mod[i] * k.eta * (k.c * o[i] + k.d);
  auto update = [&](int row, float pre) {
    if (k.standard_source[row] == 0.0f) return;  // outgoing links of modulatory neurons are fixed
    float* __restrict w = k.weights + static_cast<ptrdiff_t>(row) * stride;
    const float* __restrict on = k.active + static_cast<ptrdiff_t>(row) * stride;
    for (int i = 0; i < stride; ++i) {
      const float updated = std::clamp(w[i] + (pre * u[i] + v[i]), -10.0f, 10.0f);
      w[i] = updated * on[i];
    }
  };
  for (int j = 0; j < n_in; ++j) update(j, inputs[j]);
  update(n_in, 1.0f);
  for (int j = n_in + 1; j < k.rows; ++j) update(j, o[j - n_in - 1]);
}

NEUROMOD_CLONES void PassStride8(const KernelArgs& k, const float* in, const float* noise) {
  PassKernel<8>(k, in, noise);
}
NEUROMOD_CLONES void PassStride16(const KernelArgs& k, const float* in, const float* noise) {
  PassKernel<16>(k, in, noise);
}
NEUROMOD_CLONES void PassAnyStride(const KernelArgs& k, const float* in, const float* noise) {
  PassKernel<0>(k, in, noise);
}

}  // namespace

float Tanh(float x) { return TanhInline(x); }

float PhenotypeWeight(double gene) {
  const auto w = static_cast<float>(kMaxWeight * gene * gene * gene);
  return (w > -kWeightCut && w < kWeightCut) ? 0.0f : w;
}

float RuleCoefficient(double gene) {
  const auto c = static_cast<float>(gene * gene * gene);
  return (c > -kRuleCut && c < kRuleCut) ? 0.0f : c;
}

float LearningRate(double gene) {
  const auto eta = static_cast<float>(kMaxLearningRate * gene * gene * gene);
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

Network::Network(int max_rows) { Reserve(max_rows, (max_rows + kLanes - 1) / kLanes * kLanes); }

void Network::Reserve(int rows, int stride) {
  const auto cells = static_cast<size_t>(rows) * static_cast<size_t>(stride);
  if (weights_.size() < cells) weights_.resize(cells);
  if (outputs_.size() < static_cast<size_t>(stride)) {
    outputs_.resize(static_cast<size_t>(stride));
    modulation_.resize(static_cast<size_t>(stride));
    scratch_.resize(4 * static_cast<size_t>(stride));
  }
  if (noise_.size() < static_cast<size_t>(rows) + 1) noise_.resize(static_cast<size_t>(rows) + 1);
}

void Network::Reset(const Phenotype& phenotype) {
  p_ = &phenotype;
  Reserve(phenotype.rows, phenotype.stride);
  std::copy(phenotype.weights.begin(), phenotype.weights.end(), weights_.begin());
  std::fill(outputs_.begin(), outputs_.end(), 0.0f);
  std::fill(modulation_.begin(), modulation_.end(), 0.0f);
}

void Network::Pass(const float* inputs, const float* noise) {
  NEUROMOD_CHECK(p_ != nullptr, "Network::Pass before Reset");
  const Phenotype& p = *p_;
  const size_t s = static_cast<size_t>(p.stride);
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
                     scratch_.data() + s,
                     scratch_.data() + 2 * s,
                     scratch_.data() + 3 * s};
  if (p.stride == 8) {
    PassStride8(k, inputs, noise);
  } else if (p.stride == 16) {
    PassStride16(k, inputs, noise);
  } else {
    PassAnyStride(k, inputs, noise);
  }
}

float Network::Step(const float* inputs, int passes, float noise, Rng& rng) {
  const int rows = p_->rows;
  for (int i = 0; i < passes; ++i) {
    FillUniformNoise(rng, noise, noise_.data(), rows);
    Pass(inputs, noise_.data());
  }
  float output_noise;
  FillUniformNoise(rng, noise, &output_noise, 1);
  return outputs_[0] + output_noise;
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
