// Process-wide compute settings for LibTorch and its BLAS, behind a torch-free header so the CLI
// and the protocol can set them deliberately: each run uses one intra-op thread and
// `--threads N` runs N runs side by side, which keeps every run bit-reproducible whatever N is.
//
// OpenBLAS (the BLAS under Debian's LibTorch, and under nn/blas.h) keeps its own pthread pool,
// which `at::set_num_threads` does not reach; its idle workers spin in sched_yield between the
// tiny GEMMs of PPO (batch 4–8, width 200) and doubled the update time in measurements, so the
// BLAS thread count is set alongside LibTorch's.
#ifndef NEUROMOD_NN_RUNTIME_H_
#define NEUROMOD_NN_RUNTIME_H_

namespace neuromod::nn {

// Sets LibTorch's intra-op thread count, OpenBLAS's thread count and one inter-op thread (call
// before any tensor work).
void SetTorchThreads(int intra_op_threads);
int TorchThreads();
// Calls openblas_set_num_threads(n) if the process has OpenBLAS loaded; returns whether it did.
bool SetBlasThreads(int n);

}  // namespace neuromod::nn

#endif  // NEUROMOD_NN_RUNTIME_H_
