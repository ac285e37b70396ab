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

// The continuous-action curriculum (thesis §5.5.3's question on real physics; needs a MuJoCo
// build): Half-Cheetah directions and target velocities under the CW10 settings.
NEUROMOD_REGISTER_EXPERIMENT((experiment::ExperimentType{
    "cheetah-curriculum",
    "Chapter 5 continuous curriculum: 5 Half-Cheetah direction/velocity tasks, CW10 settings "
    "(Table 5.14)",
    "experiments/cheetah-curriculum.yaml"}));

}  // namespace neuromod::lifelong
