// What the controller sees of the feature extractor (thesis §3.7.2; reference dlpbc/penn-a
// 1f11e03, `utils/ctgraph/utils.py` run_episode), and the observation buffer the extractor is
// trained from (ObservationBuffer there).
//
// Latent → network input, per observation: z[z == 0] = 1e−5; z ← z / (max z + 1e−5) (max
// normalisation, not min–max); x = ln(z / (1 − z)); x > 1 → 1, x ≤ 0 → 0. So z ≤ 0.5·max maps to
// 0 and the largest element to (almost) 1.
//
// The buffer is circular, of capacity population × episodes × 10 (CT-graph; × 1 for the T-maze),
// and holds every observation an agent acted on, in evaluation order (individual by individual
// here). Observations are deterministic, so it stores observation ids; a training batch is
// `batch` distinct buffer slots drawn uniformly from the filled part (the reference shuffles the
// index range and takes the first `batch`).
#ifndef NEUROMOD_EVOLUTION_FEATURES_H_
#define NEUROMOD_EVOLUTION_FEATURES_H_

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <span>
#include <vector>

#include "neuromod/core/rng.h"

namespace neuromod::evolution {

// `latent` and `input` have the same length.
void LatentToInput(std::span<const float> latent, std::span<float> input);

class ObservationBuffer {
 public:
  explicit ObservationBuffer(int64_t capacity);
  void Push(std::span<const uint16_t> ids);
  int64_t size() const { return level_; }
  int64_t capacity() const { return static_cast<int64_t>(slots_.size()); }
  int64_t position() const { return position_; }
  uint16_t at(int64_t slot) const { return slots_[static_cast<size_t>(slot)]; }
  // `batch` distinct slots uniform over [0, size()) (all of them if fewer), their ids in `ids`.
  void SampleIds(int batch, Rng& rng, std::vector<uint16_t>& ids) const;
  // For checkpoints.
  const std::vector<uint16_t>& slots() const { return slots_; }
  void Restore(std::vector<uint16_t> slots, int64_t position, int64_t level);

 private:
  std::vector<uint16_t> slots_;
  int64_t position_ = 0;
  int64_t level_ = 0;
};

// The feature extractor as the evolutionary loop sees it (the autoencoders of
// systems/penna/autoencoders.h implement it with LibTorch).
class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  virtual int latent_size() const = 0;
  // Latents of `n` uint8 observations laid out contiguously → n × latent_size() floats.
  virtual void Encode(std::span<const uint8_t> observations, int n, std::span<float> latents) = 0;
  // One generation's training (the reference: 20 epochs × 128 batches of 32) on buffer
  // samples; `pixels(id)` gives the bytes of observation id. Returns the mean training loss over
  // the generation's steps (NaN if there was no step).
  using PixelLookup = std::function<std::span<const uint8_t>(int id)>;
  virtual double Train(const ObservationBuffer& buffer, const PixelLookup& pixels, Rng& rng) = 0;
  // Weights and optimiser state, for checkpoints.
  virtual void Save(std::ostream& out) const = 0;
  virtual void Load(std::istream& in) = 0;
};

}  // namespace neuromod::evolution

#endif  // NEUROMOD_EVOLUTION_FEATURES_H_
