// The built-in experiments `neuromod run <name>` knows; each is a YAML file users can read and
// copy.
#include "neuromod/experiment/experiment.h"

namespace neuromod::lifelong {

NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "ct8", "Chapter 5 CT8 curriculum: 8 goal leaves of a depth-3 CT-graph (Table 5.1)",
    "experiments/ct8.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "ct12", "Chapter 5 CT12 curriculum: depth-2 and depth-3 CT-graph leaves (Table 5.2)",
    "experiments/ct12.yaml"}));
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "ct8-multidepth", "Chapter 5 CT8 multi-depth curriculum: 2 leaves each of depth 2..5 CT-graphs",
    "experiments/ct8-multidepth.yaml"}));

NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "mg10", "Chapter 5 MG10 curriculum: Minigrid crossing worlds, two layouts each (Table 5.3)",
    "experiments/mg10.yaml"}));

}  // namespace neuromod::lifelong
