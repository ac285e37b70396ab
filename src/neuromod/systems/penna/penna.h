// The PENN-A system (thesis Ch. 3): the evolutionary loop of evolution/evolution.h with an
// autoencoder feature extractor (autoencoders.h), and the reference's settings for its three
// experiments (dlpbc/penn-a 1f11e03, README commands, `train_ctgraph.py`, `train_mcaltenv.py`):
//  - CT-graph depth 2: population 600, 200 generations, 4 trials × 100 episodes, 2 tasks
//    (switch 35..65), 16 inputs + 3 standard + 3 modulatory neurons, 5 passes, FC autoencoder,
//    buffer population × episodes × 10;
//  - CT-graph depth 3: the same with population 800;
//  - T-maze: population 800, 400 generations, 8 trials × 50 episodes, 3 tasks (segment rule),
//    8 inputs + 2 + 2 neurons, 3 passes, conv autoencoder (BCE, RMSprop 5e-4), buffer
//    population × episodes.
// Seed 1001 (CT-graph) / 1805 (T-maze), the reference's defaults.
#ifndef NEUROMOD_SYSTEMS_PENNA_PENNA_H_
#define NEUROMOD_SYSTEMS_PENNA_PENNA_H_

#include <memory>
#include <string>

#include "neuromod/core/config.h"
#include "neuromod/core/parallel.h"
#include "neuromod/evolution/communicator.h"
#include "neuromod/evolution/evolution.h"
#include "neuromod/systems/penna/autoencoders.h"

namespace neuromod::systems::penna {

struct PennaOptions {
  std::string env_name = "ctgraph";
  Json env_config = Json::object();
  evolution::EvolutionOptions evolution;
  AutoencoderOptions autoencoder;
  int threads = 1;
};

// The environments' reference configs, the same as the shipped files (checked by a test).
Json CtGraphEnvConfig(int depth);  // configs/envs/ctgraph/penna_d{2,3}.yaml
Json TMazeEnvConfig();             // configs/envs/tmaze/penna.yaml

// `env_config`: the environment's config (configs/envs/ctgraph/penna_d{2,3}.yaml,
// configs/envs/tmaze/penna.yaml).
PennaOptions CtGraphPreset(int depth, Json env_config);
PennaOptions TMazePreset(Json env_config);

class PennaRun {
 public:
  PennaRun(const PennaOptions& options, evolution::Communicator& comm);
  evolution::GenerationStats RunGeneration() { return evolution_.RunGeneration(); }
  bool done() const { return evolution_.done(); }
  evolution::Evolution& evolution() { return evolution_; }
  Autoencoder& autoencoder() { return autoencoder_; }
  const PennaOptions& options() const { return options_; }

 private:
  PennaOptions options_;
  ThreadPool pool_;
  Autoencoder autoencoder_;
  evolution::Evolution evolution_;
};

}  // namespace neuromod::systems::penna

#endif  // NEUROMOD_SYSTEMS_PENNA_PENNA_H_
