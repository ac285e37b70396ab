// The gradient buffer of a parameter that a hand-differentiated layer writes into directly
// (infrastructure for the fused layers of nn/; no thesis section).
#ifndef NEUROMOD_NN_GRAD_BUFFER_H_
#define NEUROMOD_NN_GRAD_BUFFER_H_

#include "neuromod/core/error.h"
#include "neuromod/nn/libtorch.h"

namespace neuromod::nn {

// param.grad()'s data, which must exist and be contiguous (it does once the parameters are bound
// to an optimiser); otherwise a RuntimeFailure "<owner><what> has no contiguous gradient buffer".
inline float* ContiguousGradPointer(const torch::Tensor& param, const char* owner,
                                    const char* what) {
  const torch::Tensor& grad = param.grad();
  NEUROMOD_CHECK(grad.defined() && grad.is_contiguous(), owner, what,
                 " has no contiguous gradient buffer (bind the parameters to an optimiser)");
  return grad.data_ptr<float>();
}

}  // namespace neuromod::nn

#endif  // NEUROMOD_NN_GRAD_BUFFER_H_
