#include "convert.h"

#include <limits>

namespace neuromod::python {

namespace {
// Deeper nesting is refused: a dict or list that contains itself would recurse without end.
constexpr int kMaxDepth = 64;

Json ToJsonAt(py::handle value, const std::string& where, int depth);
}  // namespace

Json ToJson(py::handle value, const std::string& where) { return ToJsonAt(value, where, 0); }

namespace {
Json ToJsonAt(py::handle value, const std::string& where, int depth) {
  if (depth > kMaxDepth) {
    throw py::value_error(where + ": nested deeper than " + std::to_string(kMaxDepth) +
                          " levels (does a dict or list contain itself?)");
  }
  if (value.is_none()) return nullptr;
  if (PyBool_Check(value.ptr())) return value.cast<bool>();
  if (PyLong_Check(value.ptr())) {
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
    if (overflow == 0) return static_cast<int64_t>(v);
    if (overflow > 0) {
      const unsigned long long u = PyLong_AsUnsignedLongLong(value.ptr());
      if (!PyErr_Occurred()) return static_cast<uint64_t>(u);
      PyErr_Clear();
    }
    throw py::value_error(where + ": integer " + py::str(value).cast<std::string>() +
                          " does not fit in 64 bits");
  }
  if (PyFloat_Check(value.ptr())) return value.cast<double>();
  if (PyUnicode_Check(value.ptr())) return value.cast<std::string>();
  if (PyDict_Check(value.ptr())) {
    Json out = Json::object();
    for (auto item : value.cast<py::dict>()) {
      if (!PyUnicode_Check(item.first.ptr())) {
        throw py::type_error(where + ": dictionary keys must be strings, got " +
                             py::repr(item.first).cast<std::string>());
      }
      const auto key = item.first.cast<std::string>();
      out[key] = ToJsonAt(item.second, where + "." + key, depth + 1);
    }
    return out;
  }
  if (PyList_Check(value.ptr()) || PyTuple_Check(value.ptr())) {
    Json out = Json::array();
    size_t i = 0;
    for (auto item : value) {
      out.push_back(ToJsonAt(item, where + "[" + std::to_string(i++) + "]", depth + 1));
    }
    return out;
  }
  // numpy arrays and scalars (np.int64, np.float32, np.bool_): their Python equivalents.
  if (py::isinstance<py::array>(value)) return ToJsonAt(value.attr("tolist")(), where, depth);
  if (py::hasattr(value, "item") && py::hasattr(value, "dtype")) {
    return ToJsonAt(value.attr("item")(), where, depth + 1);
  }
  throw py::type_error(where + ": cannot use a value of type " +
                       py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>() +
                       " (expected None, bool, int, float, str, list, dict or numpy values)");
}
}  // namespace

py::object FromJson(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null:
      return py::none();
    case Json::value_t::boolean:
      return py::bool_(value.get<bool>());
    case Json::value_t::number_integer:
      return py::int_(value.get<int64_t>());
    case Json::value_t::number_unsigned:
      return py::int_(value.get<uint64_t>());
    case Json::value_t::number_float:
      return py::float_(value.get<double>());
    case Json::value_t::string:
      return py::str(value.get<std::string>());
    case Json::value_t::array: {
      py::list out;
      for (const auto& v : value) out.append(FromJson(v));
      return out;
    }
    case Json::value_t::object: {
      py::dict out;
      for (const auto& [k, v] : value.items()) out[py::str(k)] = FromJson(v);
      return out;
    }
    default:
      return py::none();
  }
}

py::dtype NumpyDtype(env::DType dtype) {
  return dtype == env::DType::kUInt8 ? py::dtype::of<uint8_t>() : py::dtype::of<float>();
}

py::array NewArray(const py::dtype& dtype, int ndim, const py::ssize_t* dims) {
  auto& api = py::detail::npy_api::get();
  PyObject* descr = dtype.ptr();
  Py_INCREF(descr);  // PyArray_NewFromDescr steals it
  PyObject* a = api.PyArray_NewFromDescr_(
      api.PyArray_Type_, descr, ndim, const_cast<Py_intptr_t*>(dims), nullptr, nullptr, 0, nullptr);
  if (a == nullptr) throw py::error_already_set();
  return py::reinterpret_steal<py::array>(a);
}

py::array ReadOnlyView(const py::dtype& dtype, int ndim, const py::ssize_t* dims, const void* data,
                       py::handle owner) {
  py::array view(dtype, std::vector<py::ssize_t>(dims, dims + ndim), data, owner);
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

void TranslateCurrentException() {
  auto& local = py::detail::get_local_internals().registered_exception_translators;
  if (py::detail::apply_exception_translators(local)) return;
  auto& global = py::detail::get_internals().registered_exception_translators;
  if (py::detail::apply_exception_translators(global)) return;
  PyErr_SetString(PyExc_SystemError, "unknown C++ exception");
}

void ThrowNotInitialised() {
  throw py::type_error("the object was not initialised (missing __init__ call?)");
}

void AddFastMethod(py::handle cls, PyMethodDef* def) {
  PyObject* descr = PyDescr_NewMethod(reinterpret_cast<PyTypeObject*>(cls.ptr()), def);
  if (descr == nullptr) throw py::error_already_set();
  const int failed = PyObject_SetAttrString(cls.ptr(), def->ml_name, descr);
  Py_DECREF(descr);
  if (failed != 0) throw py::error_already_set();
}

}  // namespace neuromod::python
