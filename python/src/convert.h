// Conversions between Python objects and the library's JSON trees (configs, summaries, info
// dicts, environment states), shared by every binding file of the `neuromod._neuromod` module.
#ifndef NEUROMOD_PYTHON_CONVERT_H_
#define NEUROMOD_PYTHON_CONVERT_H_

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <utility>

#include "neuromod/core/config.h"
#include "neuromod/env/space.h"

namespace neuromod::python {

namespace py = pybind11;

// None, bool, int, float, str, dict (str keys), list/tuple, numpy arrays and scalars → JSON.
// Anything else is a TypeError naming `where` and the offending type.
Json ToJson(py::handle value, const std::string& where = "value");
// JSON → plain Python objects (dict, list, int, float, str, bool, None).
py::object FromJson(const Json& value);

// The numpy dtype of a space's elements.
py::dtype NumpyDtype(env::DType dtype);

// A new C-contiguous numpy array straight from numpy's C API (what py::array's constructor does,
// without its per-call shape/stride vectors): the per-step allocation of the stepping paths.
py::array NewArray(const py::dtype& dtype, int ndim, const py::ssize_t* dims);
// A read-only view of `data` kept alive by `owner`.
py::array ReadOnlyView(const py::dtype& dtype, int ndim, const py::ssize_t* dims, const void* data,
                       py::handle owner);

// The one Python exception type the module adds: a step after the episode ended (or before the
// first reset). Registered by the module; a subclass of RuntimeError.
class ResetNeeded : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Sets the Python error for the exception being handled, through pybind11's translators (the
// module's ResetNeeded, ValueError for invalid_argument, ...).
void TranslateCurrentException();

// The C++ object of a pybind11 instance of T, or TypeError when its __init__ never ran
// (`Env.__new__(Env)`, a subclass that skips the base __init__). The holder's flag is the test:
// pybind11 allocates (uninitialised) storage on a first cast, so the value pointer alone is not.
[[noreturn]] void ThrowNotInitialised();
template <typename T>
T* ObjectOf(py::handle self) {
  auto* instance = reinterpret_cast<py::detail::instance*>(self.ptr());
  // Each of these classes is a single pybind11 type (no C++ multiple bases), so its first
  // value-and-holder is T's; no type lookup on the per-step path.
  py::detail::value_and_holder v_h = instance->get_value_and_holder();
  if (!v_h.holder_constructed() || v_h.template value_ptr<T>() == nullptr) {
    ThrowNotInitialised();
  }
  return v_h.template value_ptr<T>();
}
// `cls.name(arg)` as a METH_FASTCALL method calling `(self->*Method)(arg)` straight, without
// pybind11's generic dispatcher (its argument loading and overload resolution cost more than a
// whole environment step). For the per-step methods only.
template <class T, class R, R (T::*Method)(py::handle)>
PyObject* FastUnaryMethod(PyObject* self, PyObject* const* args, Py_ssize_t nargs) {
  if (nargs != 1) {
    PyErr_Format(PyExc_TypeError, "expected 1 positional argument, got %zd", nargs);
    return nullptr;
  }
  try {
    return (ObjectOf<T>(py::handle(self))->*Method)(py::handle(args[0])).release().ptr();
  } catch (...) {
    TranslateCurrentException();
    return nullptr;
  }
}
// Wraps a member function for `.def`/`.def_property_readonly`: the call goes through ObjectOf,
// so an uninitialised instance raises TypeError instead of running on garbage storage.
template <typename C, typename R, typename... A>
auto Checked(R (C::*method)(A...)) {
  return [method](py::handle self, A... args) -> R {
    if (!py::isinstance<C>(self)) throw py::type_error("the object is not a neuromod object");
    return (ObjectOf<C>(self)->*method)(std::forward<A>(args)...);
  };
}
template <typename C, typename R, typename... A>
auto Checked(R (C::*method)(A...) const) {
  return [method](py::handle self, A... args) -> R {
    if (!py::isinstance<C>(self)) throw py::type_error("the object is not a neuromod object");
    return (ObjectOf<C>(self)->*method)(std::forward<A>(args)...);
  };
}

// Installs `function` as method `name` of pybind11 class `cls` (`def` must outlive the class).
void AddFastMethod(py::handle cls, PyMethodDef* def);

void BindEnvironments(py::module_& m);
void BindVectorEnv(py::module_& m);  // called by BindEnvironments
void BindRuns(py::module_& m);
void BindLifelong(py::module_& m);

}  // namespace neuromod::python

#endif  // NEUROMOD_PYTHON_CONVERT_H_
