// Analysis of an evolved PENN-A controller (thesis §3.5.1 "Network Analysis", Figs. 3.7 and
// 3.8): the best genome of a finished run is evaluated again, with the run's trained
// autoencoder, on a fresh trial schedule while a StepObserver (evolution/evaluate.h) records
// every non-input neuron's activation at every step.
//  - Fig. 3.7 (location neurons): per neuron, the distribution of |activation| per time step of
//    an episode (mean and 10–90% quantile band over all episodes and trials);
//  - Fig. 3.8 (reward neurons, CT-graph): per neuron, the mean activation (± sd) on the step
//    that sees a leaf image with the reward cue vs a leaf image without it;
//  - the evolved network: its born weight matrix (sources × targets, sign by colour, absent
//    connections blank) with each neuron's type — in place of the reference's graphviz drawing.
#ifndef NEUROMOD_SYSTEMS_PENNA_PENNA_ANALYSIS_H_
#define NEUROMOD_SYSTEMS_PENNA_PENNA_ANALYSIS_H_

#include <string>
#include <vector>

namespace neuromod::systems::penna {

struct NetworkAnalysis {
  std::string markdown;
  std::vector<std::string> plots;
};

// `run_dir` is DIR/<method>/seed<k> of a finished run (config.yaml, best_genome.json,
// checkpoint/autoencoder.pt); plots go to `plots_dir`. Throws RuntimeFailure if a file is
// missing or malformed.
NetworkAnalysis AnalyseBestNetwork(const std::string& run_dir, const std::string& plots_dir);

}  // namespace neuromod::systems::penna

#endif  // NEUROMOD_SYSTEMS_PENNA_PENNA_ANALYSIS_H_
