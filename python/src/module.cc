// `neuromod._neuromod`: the C++ half of the Python package (see docs/python.md). Library errors
// arrive as Python exceptions: ConfigError/UsageError (bad input) as ValueError, RuntimeFailure
// as RuntimeError, a step after the episode ended as neuromod.ResetNeeded (a RuntimeError).
#include "convert.h"

PYBIND11_MODULE(_neuromod, m) {
  namespace py = pybind11;
  m.doc() = "C++ core of the neuromod package: environments, runs, agents, lifelong runs.";
  m.attr("__version__") = NEUROMOD_VERSION;
  py::register_exception<neuromod::python::ResetNeeded>(m, "ResetNeeded", PyExc_RuntimeError);
  neuromod::python::BindEnvironments(m);
  neuromod::python::BindRuns(m);
  neuromod::python::BindLifelong(m);
}
