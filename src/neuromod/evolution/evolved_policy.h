// An evolved PENN-A controller as an env::Policy (thesis §3.4): raw observations → feature
// extractor latents → the latent transform (features.h) → `passes` network passes → the
// discretised noisy output. Each batch row has its own lifetime state (weights, activations),
// cleared by ResetState at the start of a trial, as the reference resets an agent per trial.
// Noise is drawn from the policy's own seeded generator; the mode is ignored (the reference's
// controller has no greedy variant: its only randomness is the transmission noise).
#ifndef NEUROMOD_EVOLUTION_EVOLVED_POLICY_H_
#define NEUROMOD_EVOLUTION_EVOLVED_POLICY_H_

#include <vector>

#include "neuromod/core/rng.h"
#include "neuromod/env/policy.h"
#include "neuromod/evolution/features.h"
#include "neuromod/evolution/network.h"

namespace neuromod::evolution {

class EvolvedPolicy : public env::Policy {
 public:
  // `extractor` must outlive the policy; `observation_space` is the environment's.
  EvolvedPolicy(const Genome& genome, FeatureExtractor& extractor, env::Space observation_space,
                int passes, float noise, uint64_t seed, bool plasticity = true);
  // The networks point at this policy's phenotype.
  EvolvedPolicy(const EvolvedPolicy&) = delete;
  EvolvedPolicy& operator=(const EvolvedPolicy&) = delete;

  const env::Space& observation_space() const override { return observation_space_; }
  const env::Space& action_space() const override { return action_space_; }
  void Act(std::span<const std::byte> observations, int batch, env::ActMode mode,
           env::ActionBatch actions) override;
  void ResetState(int row) override;

  const Network& network(int row) const { return networks_[static_cast<size_t>(row)]; }

 private:
  void EnsureRows(int batch);

  Phenotype phenotype_;
  FeatureExtractor& extractor_;
  env::Space observation_space_;
  env::Space action_space_ = env::Space::Discrete(3);
  int passes_;
  float noise_;
  Rng rng_;
  std::vector<Network> networks_;
  std::vector<float> latents_, inputs_;
};

}  // namespace neuromod::evolution

#endif  // NEUROMOD_EVOLUTION_EVOLVED_POLICY_H_
