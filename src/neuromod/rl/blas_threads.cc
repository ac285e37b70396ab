#include "neuromod/rl/blas_threads.h"

#include <dlfcn.h>

namespace neuromod::rl {

bool SetBlasThreads(int n) {
  using SetThreads = void (*)(int);
  void* symbol = dlsym(RTLD_DEFAULT, "openblas_set_num_threads");
  if (symbol == nullptr) return false;
  reinterpret_cast<SetThreads>(symbol)(n);
  return true;
}

}  // namespace neuromod::rl
