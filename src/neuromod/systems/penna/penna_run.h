// One PENN-A run (one run seed of a "penna" experiment) into DIR/penna/seed<k>/, per the CLI
// contract: config.yaml, generations.csv (per generation: best/mean/median/worst/std fitness,
// optimal fitness, autoencoder loss, episodes, steps and the time split), summary.json (the
// common RunSummary fields plus best_fitness/mean_fitness per generation, optimal_fitness,
// target and generations to reach it), best_genome.json, and checkpoint/ (experiment/
// run_checkpoint.h: generation, per-generation rows and time so far in state.json; the
// population, the best genome, the observation buffer and the autoencoder's weights and
// optimiser state as payload files) written every `checkpoint_interval` generations, so that
// `--resume` continues bit-identically to the uninterrupted run.
//
// Under MPI (evolution/communicator.h) every rank runs the same loop; only rank 0 writes files,
// and the ranks agree on stopping after every generation, so Ctrl-C under mpirun stops all of
// them at the same generation. Resuming under MPI needs the run directory on a file system every
// rank can read.
#ifndef NEUROMOD_SYSTEMS_PENNA_PENNA_RUN_H_
#define NEUROMOD_SYSTEMS_PENNA_PENNA_RUN_H_

#include <atomic>
#include <cstdint>
#include <string>

#include "neuromod/core/config.h"
#include "neuromod/evolution/communicator.h"
#include "neuromod/experiment/experiment.h"
#include "neuromod/systems/penna/penna_experiment.h"

namespace neuromod::systems::penna {

// One row of generations.csv.
struct GenerationRow {
  int generation = 0;
  double best = 0, mean = 0, median = 0, worst = 0, std = 0, optimal = 0;
  double extractor_loss = 0;  // NaN after the last generation (no training)
  int64_t episodes = 0, steps = 0;
  double seconds_encode = 0, seconds_evaluate = 0, seconds_reproduce = 0, seconds_train = 0;
  double seconds_wall = 0;
};

// The header of generations.csv and one line per row (shortest round-trip doubles).
std::string GenerationsCsv(const std::vector<GenerationRow>& rows);
// Reads generations.csv back; throws RuntimeFailure naming the file and line on bad input.
std::vector<GenerationRow> ReadGenerationsCsv(const std::string& path);

struct PennaRunSpec {
  const PennaExperiment* experiment = nullptr;  // resolved
  uint64_t seed = 0;                            // run seed k
  std::string dir;                              // DIR/penna/seed<k>
  int threads = 1;
  bool resume = false;
  evolution::Communicator* comm = nullptr;
  // Progress: generations finished (all seeds of the request), updated after each generation.
  std::atomic<int64_t>* generations_done = nullptr;
  std::function<void(const GenerationRow&)> on_generation;
};

experiment::RunOutcomeLine ExecutePennaRun(const PennaRunSpec& spec);

}  // namespace neuromod::systems::penna

#endif  // NEUROMOD_SYSTEMS_PENNA_PENNA_RUN_H_
