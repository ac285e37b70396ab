// Loading a network from a checkpoint into a network built from the current configuration, with
// every tensor checked (infrastructure for resuming and evaluating runs; no thesis section).
//
// torch::nn::Module::load replaces each parameter's storage with whatever the archive holds, so a
// checkpoint of a 200-unit network "loads" into a 400-unit one and later code (fused layers,
// flat optimiser buffers sized from the configuration) reads past the end of the loaded buffers.
// LoadModuleChecked instead copies each tensor into the existing one after checking that it is
// present, has the same shape and the same dtype; a mismatch is a RuntimeFailure naming the
// tensor and both shapes. Storages (and any pointers taken into them) stay as they were.
#ifndef NEUROMOD_NN_CHECKED_LOAD_H_
#define NEUROMOD_NN_CHECKED_LOAD_H_

#include <string>
#include <vector>

#include "neuromod/nn/libtorch.h"

namespace neuromod::nn {

// Loads every parameter, buffer and submodule of `module` from `archive` (as Module::save wrote
// them). `what` names the network in messages (e.g. "checkpoint agent.pt network").
void LoadModuleChecked(torch::nn::Module& module, torch::serialize::InputArchive& archive,
                       const std::string& what);

// Reads one tensor; RuntimeFailure naming `what` and `key` if it is missing, or if `sizes` is
// given and its shape differs.
torch::Tensor ReadTensorChecked(torch::serialize::InputArchive& archive, const std::string& key,
                                bool is_buffer, const std::string& what,
                                const std::vector<int64_t>* sizes = nullptr);

}  // namespace neuromod::nn

#endif  // NEUROMOD_NN_CHECKED_LOAD_H_
