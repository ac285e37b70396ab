// Argument parsing shared by the environment bindings (env_bindings.cc, vector_env_bindings.cc):
// actions, seeds and reset options from Python, with the TypeError/ValueError messages users see.
#ifndef NEUROMOD_PYTHON_ENV_HELPERS_H_
#define NEUROMOD_PYTHON_ENV_HELPERS_H_

#include <string>
#include <vector>

#include "convert.h"

namespace neuromod::python {

std::vector<py::ssize_t> Shape(const env::Space& space);
std::string TypeName(py::handle value);
// A discrete action: a Python int, a numpy integer or a 0-d integer array, in 0..n-1.
int64_t ParseIndex(py::handle action, const env::Space& space, const std::string& env_name);
// A Box action: anything numpy turns into numel() float32 values, written into `out`.
void ParseBox(py::handle action, const env::Space& space, const std::string& env_name,
              std::vector<float>& out);
// An integer in [0, 2^64 - 1].
uint64_t ParseSeed(py::handle seed);
// reset(options=...) must be None or empty.
void RejectOptions(py::handle options);

}  // namespace neuromod::python

#endif  // NEUROMOD_PYTHON_ENV_HELPERS_H_
