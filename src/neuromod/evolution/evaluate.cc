#include "neuromod/evolution/evaluate.h"

#include "neuromod/core/error.h"

namespace neuromod::evolution {

EvaluationResult EvaluateIndividual(const Phenotype& phenotype, TaskEnvironment& env,
                                    const std::vector<Trial>& schedule, int episodes,
                                    const InputTable& inputs, const EvaluationOptions& options,
                                    uint64_t seed, Network& network,
                                    std::vector<uint16_t>* observed, StepObserver* observer,
                                    NoiseSource* noise_source) {
  NEUROMOD_CHECK(inputs.num_inputs == phenotype.num_inputs, "input table of ", inputs.num_inputs,
                 " for a network of ", phenotype.num_inputs, " inputs");
  EvaluationResult result;
  double total = 0.0;
  for (size_t t = 0; t < schedule.size(); ++t) {
    const Trial& trial = schedule[t];
    Rng rng(DeriveSeed(seed, t));
    network.Reset(phenotype);
    size_t task = 0;
    env.SetGoal(trial.goals[0]);
    for (int e = 0; e < episodes; ++e) {
      while (task < trial.switches.size() && trial.switches[task] == e) {
        env.SetGoal(trial.goals[++task]);
      }
      int id = env.Reset();
      double episode_reward = 0.0;
      for (int step = 0;; ++step) {
        if (step >= options.max_episode_steps) {
          throw RuntimeFailure(internal::Concat("evaluation: an episode ran past ",
                                                options.max_episode_steps, " steps"));
        }
        if (observed != nullptr) observed->push_back(static_cast<uint16_t>(id));
        const double y = noise_source != nullptr
                             ? network.Step(inputs.row(id), options.passes, *noise_source)
                             : network.Step(inputs.row(id), options.passes, options.noise, rng);
        const int64_t action = DiscreteAction(y);
        const TaskStep s = env.Step(action);
        episode_reward += s.reward;
        ++result.steps;
        if (observer != nullptr) {
          observer->OnStep(static_cast<int>(t), e, step, id, y, action, network, s.reward);
        }
        if (s.done) break;
        id = s.observation;
      }
      total += episode_reward;
      ++result.episodes;
    }
  }
  result.fitness = schedule.empty() ? 0.0 : total / static_cast<double>(schedule.size());
  return result;
}

}  // namespace neuromod::evolution
