// The PENN-A generation loop (thesis §3.4–3.5; reference dlpbc/penn-a 1f11e03,
// `train_ctgraph.py` / `train_mcaltenv.py` main): per generation
//   1. draw the trial schedule (shared by the population);
//   2. encode every distinct observation once with the current feature extractor and transform
//      the latents into the network-input table;
//   3. evaluate every individual (threads × MPI ranks), recording the observations acted on;
//   4. unless it is the last generation: select, reproduce (the next population), push the
//      recorded observations into the circular buffer (in individual order) and train the
//      feature extractor on it. Generation 0 is evaluated with the untrained extractor.
// Streams (core/rng.h DeriveSeed from the run seed): schedule of generation g, noise of
// individual i in generation g (then per trial), the selection plan, child i's operators, the
// extractor's batch sampling — so results depend on neither the thread count nor the number of
// MPI ranks.
#ifndef NEUROMOD_EVOLUTION_EVOLUTION_H_
#define NEUROMOD_EVOLUTION_EVOLUTION_H_

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "neuromod/core/config.h"
#include "neuromod/core/parallel.h"
#include "neuromod/evolution/communicator.h"
#include "neuromod/evolution/evaluate.h"
#include "neuromod/evolution/features.h"
#include "neuromod/evolution/ga.h"
#include "neuromod/evolution/genome.h"
#include "neuromod/evolution/schedule.h"

namespace neuromod::evolution {

struct EvolutionOptions {
  GaOptions ga;
  ScheduleOptions schedule;
  EvaluationOptions evaluation;
  int generations = 200;
  uint64_t seed = 1001;
  bool plasticity = true;
  // Circular observation buffer: population × episodes × buffer_factor (CT-graph 10, T-maze 1).
  int buffer_factor = 10;
  bool train_extractor = true;
  double goal_reward = 1.0;  // for the optimal fitness
};

struct GenerationStats {
  int generation = 0;
  double best = 0, mean = 0, worst = 0, std = 0;  // population fitness (std: population sd)
  double optimal = 0;                             // optimal fitness under this schedule
  // Mean feature-extractor loss of the training after this generation (NaN: no training, e.g.
  // after the last generation or with train_extractor off).
  double extractor_loss = std::numeric_limits<double>::quiet_NaN();
  int best_index = 0;
  int64_t episodes = 0, steps = 0;
  // Wall-clock seconds of each part on this rank.
  double seconds_encode = 0, seconds_evaluate = 0, seconds_reproduce = 0, seconds_train = 0;
};

class Evolution {
 public:
  // `extractor`, `pool` and `comm` must outlive the Evolution.
  Evolution(const EvolutionOptions& options, std::string env_name, Json env_config,
            FeatureExtractor& extractor, ThreadPool& pool, Communicator& comm);

  // Runs the next generation (steps 1–4 above). Throws when done().
  GenerationStats RunGeneration();
  bool done() const { return generation_ >= options_.generations; }
  int generation() const { return generation_; }

  const std::vector<Genome>& population() const { return population_; }
  // The last evaluated generation's fitness and its best individual.
  const std::vector<double>& fitness() const { return fitness_; }
  const Genome& best_genome() const { return best_; }
  const ObservationBuffer& buffer() const { return buffer_; }
  const std::vector<Trial>& schedule() const { return schedule_; }
  const InputTable& inputs() const { return inputs_; }
  TaskEnvironment& environment(int worker) { return *envs_[static_cast<size_t>(worker)]; }
  const EvolutionOptions& options() const { return options_; }

  // Checkpoint support: the state that, with the extractor's, continues the run identically.
  struct State {
    int generation = 0;
    std::vector<Genome> population;
    Genome best;
    std::vector<uint16_t> buffer_slots;
    int64_t buffer_position = 0, buffer_level = 0;
  };
  State GetState() const;
  void SetState(State state);

  // Encodes the distinct observations with the extractor into the input table (step 2).
  void EncodeObservations();

 private:
  EvolutionOptions options_;
  FeatureExtractor& extractor_;
  ThreadPool& pool_;
  Communicator& comm_;
  std::vector<std::unique_ptr<TaskEnvironment>> envs_;  // one per worker
  std::vector<Network> networks_;                       // one per worker
  std::vector<Genome> population_;
  std::vector<double> fitness_;
  std::vector<std::vector<uint16_t>> observed_;  // per individual of this rank's block
  Genome best_;
  ObservationBuffer buffer_;
  std::vector<Trial> schedule_;
  InputTable inputs_;
  int generation_ = 0;
};

// Population statistics as the reference logs them (float32 mean/std over the population).
GenerationStats PopulationStats(const std::vector<double>& fitness);

}  // namespace neuromod::evolution

#endif  // NEUROMOD_EVOLUTION_EVOLUTION_H_
