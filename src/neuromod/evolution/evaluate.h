// Fitness evaluation of one individual (thesis §3.4 fitness function; reference dlpbc/penn-a
// 1f11e03, `utils/ctgraph/utils.py` evaluate_agent / run_episode): for each trial the network is
// reset to its born phenotype, the trial's first goal is set, and the episodes run one after the
// other (the goal switching before each switch episode); in an episode the network acts on every
// non-terminal observation (`passes` synchronous passes, then the discretised noisy output),
// and the episode's rewards are summed. Fitness = mean over trials of the summed rewards.
// Inputs come from a table with one row per observation id (the encoded, transformed latent of
// each distinct observation), so the loop touches no feature extractor and allocates nothing.
#ifndef NEUROMOD_EVOLUTION_EVALUATE_H_
#define NEUROMOD_EVOLUTION_EVALUATE_H_

#include <cstdint>
#include <span>
#include <vector>

#include "neuromod/core/rng.h"
#include "neuromod/evolution/network.h"
#include "neuromod/evolution/schedule.h"
#include "neuromod/evolution/task_env.h"

namespace neuromod::evolution {

struct EvaluationOptions {
  int passes = 5;                // synchronous passes per environment step (CT-graph 5, T-maze 3)
  float noise = 0.001f;          // transmission noise ν
  int max_episode_steps = 1000;  // safety bound; the shipped environments end far earlier
  // Arithmetic of the networks the evolution loop builds (network.h; kReference: the authors'
  // float64 activations, several times slower).
  Precision precision = Precision::kFloat;
};

// Row `id` (num_inputs floats) is the network input for observation id.
struct InputTable {
  int num_inputs = 0;
  std::vector<float> values;
  const float* row(int id) const {
    return values.data() + static_cast<size_t>(id) * static_cast<size_t>(num_inputs);
  }
};

struct EvaluationResult {
  double fitness = 0.0;
  int64_t episodes = 0;
  int64_t steps = 0;  // network steps (observations acted on)
};

// Optional per-step record for analysis (Figs. 3.7, 3.8): called after each network step.
struct StepObserver {
  virtual ~StepObserver() = default;
  // `y` is the network's noisy output, `action` the action it mapped to.
  virtual void OnStep(int trial, int episode, int step, int observation, double y, int64_t action,
                      const Network& net, double reward) = 0;
};

// Evaluates `phenotype` on `schedule`. Trial t draws its noise from Rng(DeriveSeed(seed, t)), or
// every noise value comes from `noise_source` if one is given (tests: the reference's stream).
// Observation ids acted on are appended to `observed` (if given), in order.
EvaluationResult EvaluateIndividual(const Phenotype& phenotype, TaskEnvironment& env,
                                    const std::vector<Trial>& schedule, int episodes,
                                    const InputTable& inputs, const EvaluationOptions& options,
                                    uint64_t seed, Network& network,
                                    std::vector<uint16_t>* observed = nullptr,
                                    StepObserver* observer = nullptr,
                                    NoiseSource* noise_source = nullptr);

}  // namespace neuromod::evolution

#endif  // NEUROMOD_EVOLUTION_EVALUATE_H_
