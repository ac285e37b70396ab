// The neuromodulated Hebbian network of thesis §3.4.2 (Soltoggio et al. 2008), exactly as the
// reference runs it (dlpbc/penn-a 1f11e03, `core/agent.py` class Agent: produce_phenotype,
// perform_action, forward_pass, update_weights).
//
// Phenotype (immutable, from a Genome): W = 10·g³ with |W| < 0.1 set to 0 — those connections
// are absent for the whole lifetime; A..D = g³ with |·| < 0.01 set to 0; η = 100·g³ clipped to
// [−100, 100]. Plastic only if the network has a modulatory neuron (and plasticity is on).
//
// Network (mutable lifetime state, preallocated; no allocation per step). One pass:
//   x   = [input, 1, o_prev] + U(−ν, ν) element-wise
//   a_i = Σ_{j standard} W_ji·x_j,   m_i = Σ_{j modulatory} W_ji·x_j   (inputs, bias: standard)
//   o_i = tanh(a_i / 2) for every non-input neuron (modulatory ones too)
//   if plastic: mod_i = tanh(m_i / 2), p = [input (noise-free), 1, o_new],
//       ΔW_ji = mod_i·η·(A·p_j·o_i + B·p_j + C·o_i + D) for standard sources j (rows of
//       modulatory sources stay fixed); W ← clip(W + ΔW, −10, 10); absent connections stay 0.
// An environment step runs `passes` passes (5 for CT-graph, 3 for the T-maze) and returns
// y = o_output + U(−ν, ν); DiscreteAction maps y > 0.33 → 2, y < −0.33 → 1, else 0 (compared in
// double, as the reference compares its float64 output with the Python float 0.33).
// Precision::kFloat (the default, the fast path): weights and activations float32.
// Precision::kReference: the reference's mixed precision — weights stored as float32 (its
// `nn_phenotype` array), activations, modulations, noise and ΔW in float64, tanh from libm (as
// numpy's), ΔW evaluated in the reference's order mod·(η·(A·p·o + B·p + C·o + D)); a scalar loop,
// several times slower, used to check the evaluation against the authors' code
// (evolution/penna_trace_test.cc) and available as an evaluation option.
#ifndef NEUROMOD_EVOLUTION_NETWORK_H_
#define NEUROMOD_EVOLUTION_NETWORK_H_

#include <cstdint>
#include <span>
#include <vector>

#include "neuromod/core/rng.h"
#include "neuromod/evolution/genome.h"

namespace neuromod::evolution {

inline constexpr double kMaxWeight = 10.0;
inline constexpr double kWeightCut = 0.1;
inline constexpr double kRuleCut = 0.01;
inline constexpr double kMaxLearningRate = 100.0;
inline constexpr double kActionThreshold = 0.33;

// The genotype→phenotype maps of one gene.
// As the reference computes them: weight genes are float64 (10·g³ rounded to float32), rule
// genes float32 (A..D = powf(g, 3), η = float32(100·pow(double(g), 3))).
float PhenotypeWeight(double gene);  // 10·g³, 0 when |10·g³| < 0.1
float RuleCoefficient(double gene);  // g³, 0 when |g³| < 0.01
float LearningRate(double gene);     // 100·g³ clipped to [−100, 100]

struct Phenotype {
  int num_inputs = 0;  // without the bias
  int rows = 0;        // every neuron (source rows)
  int targets = 0;     // non-input neurons
  int num_outputs = 1;
  int stride = 0;              // targets rounded up to a multiple of 8 (padding columns are absent)
  std::vector<float> weights;  // rows × stride, the born weights
  std::vector<float> active;   // rows × stride, 1 for a connection, 0 for none
  std::vector<float> standard_source;    // rows: 1 for standard sources, else 0
  std::vector<float> modulatory_source;  // rows: 1 − standard_source
  float a = 0, b = 0, c = 0, d = 0, eta = 0;
  bool plastic = false;

  float weight(int row, int target) const {
    return weights[static_cast<size_t>(row) * static_cast<size_t>(stride) +
                   static_cast<size_t>(target)];
  }
};

// `plasticity` false: the reference's --no-hebbian-plasticity.
Phenotype MakePhenotype(const Genome& genome, bool plasticity = true);

// Maps the noisy output to the environment action (thesis §3.7.2).
inline int64_t DiscreteAction(double y) {
  return y > kActionThreshold ? 2 : (y < -kActionThreshold ? 1 : 0);
}

enum class Precision { kFloat, kReference };

// Transmission noise values supplied from outside (tests: the reference's numpy stream), in the
// order the reference draws them: per pass one value per source row, then one for the output.
class NoiseSource {
 public:
  virtual ~NoiseSource() = default;
  virtual void Fill(double* out, int n) = 0;
};

class Network {
 public:
  // Preallocates for networks of up to `max_rows` neurons (grows in Reset if needed).
  explicit Network(int max_rows = 64, Precision precision = Precision::kFloat);

  // Start of a trial: weights back to the born phenotype, all outputs 0.
  void Reset(const Phenotype& phenotype);
  // One synchronous pass with the given per-row noise values (rows() of them).
  void Pass(const float* inputs, const float* noise);
  // One environment step: `passes` passes, noise U(−ν, ν) from `rng`, returns the noisy output.
  double Step(const float* inputs, int passes, float noise, Rng& rng);
  // The same with the noise values taken from `noise`.
  double Step(const float* inputs, int passes, NoiseSource& noise);

  Precision precision() const { return precision_; }

  // Current lifetime weights (rows × stride), outputs (targets) and modulatory activations
  // (float copies of the float64 values under Precision::kReference).
  float weight(int row, int target) const {
    return weights_[static_cast<size_t>(row) * static_cast<size_t>(p_->stride) +
                    static_cast<size_t>(target)];
  }
  std::span<const float> outputs() const {
    return {outputs_.data(), static_cast<size_t>(p_->targets)};
  }
  std::span<const float> modulation() const {
    return {modulation_.data(), static_cast<size_t>(p_->targets)};
  }
  const Phenotype& phenotype() const { return *p_; }

 private:
  void Reserve(int rows, int stride);
  void PassReference(const float* inputs, const double* noise);

  Precision precision_;
  const Phenotype* p_ = nullptr;
  std::vector<float> weights_;     // rows × stride
  std::vector<float> outputs_;     // stride
  std::vector<float> modulation_;  // stride
  std::vector<float> noise_;       // rows
  std::vector<float> scratch_;     // 3 × rows
  // Precision::kReference state: outputs and modulations (stride), noise and pre (rows).
  std::vector<double> outputs_d_, modulation_d_, noise_d_, pre_d_, x_d_;
};

// Fills `out` with U(−amplitude, amplitude) floats, two per 64-bit draw (24 bits each).
void FillUniformNoise(Rng& rng, float amplitude, float* out, int n);

// tanh(x) for float, accurate to a few ulp, branch-free so that loops over it vectorise.
float Tanh(float x);

}  // namespace neuromod::evolution

#endif  // NEUROMOD_EVOLUTION_NETWORK_H_
