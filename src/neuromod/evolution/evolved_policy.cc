#include "neuromod/evolution/evolved_policy.h"

#include "neuromod/core/error.h"

namespace neuromod::evolution {

EvolvedPolicy::EvolvedPolicy(const Genome& genome, FeatureExtractor& extractor,
                             env::Space observation_space, int passes, float noise, uint64_t seed,
                             bool plasticity)
    : phenotype_(MakePhenotype(genome, plasticity)),
      extractor_(extractor),
      observation_space_(std::move(observation_space)),
      passes_(passes),
      noise_(noise),
      rng_(seed) {
  if (extractor.latent_size() != genome.num_inputs) {
    throw UsageError(internal::Concat("evolved policy: the extractor has ", extractor.latent_size(),
                                      " latents; the genome ", genome.num_inputs, " inputs"));
  }
  if (observation_space_.dtype != env::DType::kUInt8) {
    throw UsageError("evolved policy: the feature extractor reads uint8 observations");
  }
}

void EvolvedPolicy::EnsureRows(int batch) {
  while (static_cast<int>(networks_.size()) < batch) {
    networks_.emplace_back(phenotype_.rows);
    networks_.back().Reset(phenotype_);
  }
}

void EvolvedPolicy::Act(std::span<const std::byte> observations, int batch, env::ActMode mode,
                        env::ActionBatch actions) {
  (void)mode;
  const size_t bytes = observation_space_.bytes();
  NEUROMOD_CHECK(observations.size() == bytes * static_cast<size_t>(batch) &&
                     actions.discrete.size() >= static_cast<size_t>(batch),
                 "evolved policy: batch of ", batch);
  EnsureRows(batch);
  const int latent = extractor_.latent_size();
  latents_.resize(static_cast<size_t>(batch * latent));
  inputs_.resize(latents_.size());
  extractor_.Encode({reinterpret_cast<const uint8_t*>(observations.data()), observations.size()},
                    batch, latents_);
  for (int r = 0; r < batch; ++r) {
    const auto offset = static_cast<size_t>(r * latent);
    const auto n = static_cast<size_t>(latent);
    LatentToInput(std::span<const float>(latents_).subspan(offset, n),
                  std::span<float>(inputs_).subspan(offset, n));
    const double y =
        networks_[static_cast<size_t>(r)].Step(inputs_.data() + offset, passes_, noise_, rng_);
    actions.discrete[static_cast<size_t>(r)] = DiscreteAction(y);
  }
}

void EvolvedPolicy::ResetState(int row) {
  if (row < 0) {
    for (auto& n : networks_) n.Reset(phenotype_);
  } else if (row < static_cast<int>(networks_.size())) {
    networks_[static_cast<size_t>(row)].Reset(phenotype_);
  }
}

}  // namespace neuromod::evolution
