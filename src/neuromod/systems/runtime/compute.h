// Process-wide compute settings for LibTorch, behind a torch-free header so the CLI and the
// protocol can set them deliberately: each run uses one intra-op thread and `--threads N` runs N
// runs side by side, which keeps every run bit-reproducible whatever N is.
#ifndef NEUROMOD_SYSTEMS_RUNTIME_COMPUTE_H_
#define NEUROMOD_SYSTEMS_RUNTIME_COMPUTE_H_

namespace neuromod::runtime {

// Sets LibTorch's intra-op (and OpenBLAS's) thread count and one inter-op thread (call before
// any tensor work).
void SetTorchThreads(int intra_op_threads);
int TorchThreads();

}  // namespace neuromod::runtime

#endif  // NEUROMOD_SYSTEMS_RUNTIME_COMPUTE_H_
