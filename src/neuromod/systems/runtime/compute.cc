#include "neuromod/systems/runtime/compute.h"

#include <ATen/Parallel.h>

#include "neuromod/rl/blas_threads.h"

namespace neuromod::runtime {

void SetTorchThreads(int intra_op_threads) {
  at::set_num_threads(intra_op_threads);
  // OpenBLAS keeps its own pool, which LibTorch's setting does not reach.
  rl::SetBlasThreads(intra_op_threads);
  static bool inter_op_set = false;  // may be set only once per process
  if (!inter_op_set) {
    at::set_num_interop_threads(1);
    inter_op_set = true;
  }
}

int TorchThreads() { return at::get_num_threads(); }

}  // namespace neuromod::runtime
