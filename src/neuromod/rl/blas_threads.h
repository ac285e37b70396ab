// OpenBLAS thread count (the BLAS under Debian's LibTorch). `torch::set_num_threads` does not
// reach OpenBLAS's own pthread pool, whose idle workers spin in sched_yield between the tiny
// GEMMs of PPO (batch 4–8, width 200) and doubled the update time in measurements; runs here use
// one thread per seed, so callers set it to 1 alongside LibTorch's intra-op threads.
#ifndef NEUROMOD_RL_BLAS_THREADS_H_
#define NEUROMOD_RL_BLAS_THREADS_H_

namespace neuromod::rl {

// Calls openblas_set_num_threads(n) if the process has OpenBLAS loaded; returns whether it did.
bool SetBlasThreads(int n);

}  // namespace neuromod::rl

#endif  // NEUROMOD_RL_BLAS_THREADS_H_
