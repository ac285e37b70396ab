#include "neuromod/nn/runtime.h"

#include <ATen/Parallel.h>
#include <dlfcn.h>

namespace neuromod::nn {

bool SetBlasThreads(int n) {
  using SetThreads = void (*)(int);
  void* symbol = dlsym(RTLD_DEFAULT, "openblas_set_num_threads");
  if (symbol == nullptr) return false;
  reinterpret_cast<SetThreads>(symbol)(n);
  return true;
}

void SetTorchThreads(int intra_op_threads) {
  at::set_num_threads(intra_op_threads);
  SetBlasThreads(intra_op_threads);  // OpenBLAS's own pool, which LibTorch's setting misses
  static bool inter_op_set = false;  // may be set only once per process
  if (!inter_op_set) {
    at::set_num_interop_threads(1);
    inter_op_set = true;
  }
}

int TorchThreads() { return at::get_num_threads(); }

}  // namespace neuromod::nn
