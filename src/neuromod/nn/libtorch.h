// The parts of LibTorch that neuromod's torch layer uses (infrastructure; no thesis section):
// tensors and autograd, nn::Module with Linear and Sequential, the Adam/RMSprop/SGD optimisers,
// archives (checkpoints) and the thread/grad-mode utilities.
//
// Every torch-using file includes this header instead of <torch/torch.h>, and it is the torch
// targets' precompiled header. GCC instantiates a PCH's pending templates again at the end of every
// unit that uses it, so the header's breadth is paid per file: <torch/torch.h> (all of nn's
// modules, data loaders, JIT, FFT, linalg, ...) costs ≈ 8.8 s of compiler time for an empty unit
// here, this subset ≈ 6 s. A file that needs more (nn::functional, GRUCell, cuda) includes that
// LibTorch header itself, next to this one.
#ifndef NEUROMOD_NN_LIBTORCH_H_
#define NEUROMOD_NN_LIBTORCH_H_

#include <torch/autograd.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/modules/linear.h>
#include <torch/optim/adam.h>
#include <torch/optim/rmsprop.h>
#include <torch/optim/sgd.h>
#include <torch/serialize.h>
#include <torch/types.h>
#include <torch/utils.h>

#endif  // NEUROMOD_NN_LIBTORCH_H_
