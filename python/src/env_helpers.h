// Argument parsing shared by the environment bindings (env_bindings.cc, vector_env_bindings.cc):
// actions, seeds and reset options from Python, with the TypeError/ValueError messages users see.
#ifndef NEUROMOD_PYTHON_ENV_HELPERS_H_
#define NEUROMOD_PYTHON_ENV_HELPERS_H_

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "convert.h"
#include "neuromod/env/environment.h"

namespace neuromod::python {

std::vector<py::ssize_t> Shape(const env::Space& space);
std::string TypeName(py::handle value);
// A discrete action: a Python int, a numpy integer, a 0-d integer array or a one-element integer
// torch tensor, in 0..n-1 (floats of any kind are a TypeError).
int64_t ParseIndex(py::handle action, const env::Space& space, const std::string& env_name);
// A Box action: anything numpy turns into numel() float32 values, written into `out`.
void ParseBox(py::handle action, const env::Space& space, const std::string& env_name,
              std::vector<float>& out);
// An integer in [0, 2^64 - 1].
uint64_t ParseSeed(py::handle seed);
// reset(options=...) must be None or empty.
void RejectOptions(py::handle options);
// A 64-bit seed from the operating system's entropy (std::random_device): what an environment
// reset for the first time without a seed uses, as Gymnasium does, unless a default seed is set.
uint64_t EntropySeed();
// An H×W×3 uint8 picture of `env` showing observation `obs` (its current one): 2-D uint8
// observations (CT-graph images) in grey, else the environment's own first picture when it draws
// one of the current state (Minigrid: the full grid; the default pictures of other observations
// are one-row strips of every distinct observation, not of the current one), else the
// observation as a one-row strip scaled to its bounds (or to its own range when unbounded).
py::array RenderPicture(const env::Environment& env, std::span<const std::byte> obs);

}  // namespace neuromod::python

#endif  // NEUROMOD_PYTHON_ENV_HELPERS_H_
