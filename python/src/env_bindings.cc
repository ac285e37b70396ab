// The C++ environments seen from Python: `_Env` (one instance, Gymnasium's reset/step
// signatures) and `_VectorEnv` (N copies stepped in C++ with same-step auto-reset, batched numpy
// arrays in and out). The pure-Python layer (neuromod/env.py) adds the spaces, `spec` and the
// Gymnasium base class; stepping stays here, so a step costs one C++ call.
//
// Rules a Python user sees: observations are fresh numpy arrays of the C++ dtype (uint8 images
// stay uint8); `step` before the first `reset`, or after an episode ended, raises ResetNeeded;
// an action of the wrong type raises TypeError, one out of range or of the wrong shape
// ValueError — checked before anything is stepped, so a bad batch leaves every copy unchanged.
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "convert.h"
#include "neuromod/cli/commands.h"
#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/registry.h"
#include "neuromod/env/vector_env.h"

namespace neuromod::python {
namespace {

std::vector<py::ssize_t> Shape(const env::Space& space) {
  return {space.shape.begin(), space.shape.end()};
}

std::string TypeName(py::handle value) {
  return py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>();
}

// A discrete action: a Python int, a numpy integer or a 0-d integer array, in 0..n-1.
int64_t ParseIndex(py::handle action, const env::Space& space, const std::string& env_name) {
  if (PyLong_CheckExact(action.ptr())) {  // the common case, without attribute lookups
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(action.ptr(), &overflow);
    if (overflow == 0 && v >= 0 && v < space.n) return v;
  }
  const bool is_float = PyFloat_Check(action.ptr()) ||
                        (py::hasattr(action, "dtype") &&
                         py::str(action.attr("dtype").attr("kind")).cast<std::string>() == "f");
  PyObject* index = is_float ? nullptr : PyNumber_Index(action.ptr());
  if (index == nullptr) {
    PyErr_Clear();
    throw py::type_error("environment '" + env_name +
                         "': a discrete action must be an integer in 0.." +
                         std::to_string(space.n - 1) + ", got " + TypeName(action) + " " +
                         py::repr(action).cast<std::string>());
  }
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(index, &overflow);
  Py_DECREF(index);
  if (overflow != 0 || v < 0 || v >= space.n) {
    throw py::value_error("environment '" + env_name + "': action " +
                          py::repr(action).cast<std::string>() +
                          " is out of range; valid actions are 0.." + std::to_string(space.n - 1));
  }
  return v;
}

// A Box action: anything numpy turns into numel() float32 values.
void ParseBox(py::handle action, const env::Space& space, const std::string& env_name,
              std::vector<float>& out) {
  py::array values;
  try {
    values = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(action);
  } catch (const py::error_already_set&) {
    values = py::array();
  }
  if (!values || values.size() != space.numel()) {
    PyErr_Clear();
    throw py::value_error("environment '" + env_name + "': a continuous action must be " +
                          std::to_string(space.numel()) + " numbers (shape " +
                          py::repr(py::tuple(py::cast(Shape(space)))).cast<std::string>() +
                          "), got " + py::repr(action).cast<std::string>());
  }
  std::memcpy(out.data(), values.data(), out.size() * sizeof(float));
}

uint64_t ParseSeed(py::handle seed) {
  if (!PyLong_Check(seed.ptr()) && !py::hasattr(seed, "__index__")) {
    throw py::type_error("seed must be an integer in [0, 2**64 - 1], got " + TypeName(seed));
  }
  const py::int_ value(py::reinterpret_steal<py::object>(PyNumber_Index(seed.ptr())));
  if (value < py::int_(0) || value > py::int_(UINT64_MAX)) {
    throw py::value_error("seed " + py::repr(seed).cast<std::string>() +
                          " is outside [0, 2**64 - 1]");
  }
  return value.cast<uint64_t>();
}

void RejectOptions(py::handle options) {
  if (options.is_none()) return;
  if (!PyDict_Check(options.ptr())) throw py::type_error("reset options must be a dict or None");
  if (py::len(options) > 0) {
    throw py::value_error("reset options are not supported by neuromod environments (got " +
                          py::repr(options).cast<std::string>() +
                          "); configure the environment through make(...)");
  }
}

// Interned Python strings for the few state names an environment reports.
class StateNames {
 public:
  py::object Get(std::string_view name) {
    for (auto& [n, s] : cache_) {
      if (n == name) return s;
    }
    cache_.emplace_back(std::string(name), py::str(std::string(name)));
    return cache_.back().second;
  }

 private:
  std::vector<std::pair<std::string, py::object>> cache_;
};

class PyEnv {
 public:
  PyEnv(const std::string& name, py::handle config) : name_(name) {
    const auto& type = env::EnvironmentRegistry::Global().Get(name, "environment");
    const Json tree = config.is_none() ? Json::object() : ToJson(config, "config");
    env_ = type.factory(tree);
    resolved_ = type.resolve(tree);
    obs_shape_ = Shape(env_->observation_space());
    obs_dtype_ = NumpyDtype(env_->observation_space().dtype);
    last_obs_.resize(env_->observation_space().bytes());
    action_values_.resize(static_cast<size_t>(env_->action_space().numel()));
  }

  py::tuple Reset(py::handle seed, py::handle options) {
    RejectOptions(options);
    py::array obs = NewArray(obs_dtype_, static_cast<int>(obs_shape_.size()), obs_shape_.data());
    const std::span<std::byte> out(static_cast<std::byte*>(obs.mutable_data()), last_obs_.size());
    if (!seed.is_none()) {
      env_->Reset(ParseSeed(seed), out);
    } else if (!started_) {
      env_->Reset(0, out);  // a fresh environment's stream is seed 0 (deterministic)
    } else {
      env_->Reset(out);  // continues the environment's random stream
    }
    started_ = true;
    episode_over_ = false;
    std::memcpy(last_obs_.data(), out.data(), out.size());
    return py::make_tuple(std::move(obs), Info());
  }

  py::tuple Step(py::handle action) {
    if (!started_ || episode_over_) {
      throw ResetNeeded("environment '" + name_ + "': " +
                        (started_ ? "the episode has ended (terminated or truncated)"
                                  : "the environment has not been reset") +
                        "; call reset() before step()");
    }
    const env::Space& space = env_->action_space();
    const env::Action a = space.is_discrete()
                              ? env::Action::Discrete(ParseIndex(action, space, name_))
                              : (ParseBox(action, space, name_, action_values_),
                                 env::Action::Continuous(action_values_));
    py::array obs = NewArray(obs_dtype_, static_cast<int>(obs_shape_.size()), obs_shape_.data());
    const std::span<std::byte> out(static_cast<std::byte*>(obs.mutable_data()), last_obs_.size());
    const env::StepResult r = env_->Step(a, out);
    episode_over_ = r.done();
    std::memcpy(last_obs_.data(), out.data(), out.size());
    return py::make_tuple(std::move(obs), r.reward, r.terminated, r.truncated, Info());
  }

  // The current observation as an H×W×3 uint8 picture: 2-D uint8 observations (CT-graph images)
  // in grey, else the environment's own first picture when it draws one of the current state
  // (Minigrid: the full grid; the default pictures of other observations are one-row strips of
  // every distinct observation, not of the current one), else the current observation as a
  // one-row strip scaled to its bounds (or to its own range when unbounded).
  py::array Render() const {
    const env::Space& space = env_->observation_space();
    int h = 0, w = 0;
    std::vector<uint8_t> rgb;
    if (space.dtype == env::DType::kUInt8 && space.shape.size() == 2) {
      h = static_cast<int>(space.shape[0]);
      w = static_cast<int>(space.shape[1]);
      rgb.resize(static_cast<size_t>(h * w * 3));
      for (size_t i = 0; i < last_obs_.size(); ++i) {
        rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = static_cast<uint8_t>(last_obs_[i]);
      }
    } else if (auto images = env_->RenderImages(); !images.empty() && images[0].height > 1) {
      h = images[0].height;
      w = images[0].width;
      rgb = std::move(images[0].rgb);
    } else {
      const auto n = static_cast<size_t>(space.numel());
      std::vector<double> v(n);
      for (size_t i = 0; i < n; ++i) {
        v[i] = space.dtype == env::DType::kUInt8
                   ? static_cast<double>(static_cast<uint8_t>(last_obs_[i]))
                   : reinterpret_cast<const float*>(last_obs_.data())[i];
      }
      double lo = space.min_low(), hi = space.max_high();
      if (!std::isfinite(lo) || !std::isfinite(hi) || hi <= lo) {
        lo = *std::min_element(v.begin(), v.end());
        hi = *std::max_element(v.begin(), v.end());
      }
      h = 1;
      w = static_cast<int>(n);
      rgb.resize(n * 3);
      for (size_t i = 0; i < n; ++i) {
        const double x = hi > lo ? (v[i] - lo) * 255.0 / (hi - lo) : 0.0;
        rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] =
            static_cast<uint8_t>(std::clamp(x, 0.0, 255.0));
      }
    }
    py::array_t<uint8_t> out({h, w, 3});
    std::memcpy(out.mutable_data(), rgb.data(), rgb.size());
    return out;
  }

  const std::string& name() const { return name_; }
  py::object config() const { return FromJson(resolved_); }
  py::object observation_space() const { return FromJson(env_->observation_space().ToJson()); }
  py::object action_space() const { return FromJson(env_->action_space().ToJson()); }
  py::object max_episode_steps() const {
    const auto m = env_->max_episode_steps();
    return m ? py::object(py::int_(*m)) : py::none();
  }
  py::object Describe() const { return FromJson(env_->Describe()); }
  std::string state_name() const { return std::string(env_->state_name()); }
  py::object GetState() const { return FromJson(env_->GetState()); }
  void SetState(py::handle state) {
    env_->SetState(ToJson(state, "state"));
    started_ = true;
    episode_over_ = false;
  }
  py::list DistinctObservations() const {
    py::list out;
    const env::Space& space = env_->observation_space();
    for (const auto& o : env_->DistinctObservations()) {
      py::array a(NumpyDtype(space.dtype), Shape(space));
      const size_t bytes = o.pixels.empty() ? o.values.size() * 4 : o.pixels.size();
      if (bytes != space.bytes()) continue;
      std::memcpy(a.mutable_data(),
                  o.pixels.empty() ? static_cast<const void*>(o.values.data())
                                   : static_cast<const void*>(o.pixels.data()),
                  bytes);
      out.append(py::make_tuple(o.label, std::move(a)));
    }
    return out;
  }

 private:
  py::dict Info() {
    py::dict info;
    const std::string_view state = env_->state_name();
    if (!state.empty()) PyDict_SetItem(info.ptr(), state_key_.ptr(), states_.Get(state).ptr());
    return info;
  }

  std::string name_;
  std::unique_ptr<env::Environment> env_;
  Json resolved_;
  std::vector<py::ssize_t> obs_shape_;
  py::dtype obs_dtype_;
  std::vector<std::byte> last_obs_;
  std::vector<float> action_values_;
  bool started_ = false;
  bool episode_over_ = false;
  StateNames states_;
  py::str state_key_ = py::str("state");
};

// N copies in one C++ VectorEnv. Arrays returned are fresh copies of the batch buffers (one
// memcpy per array, never per element) unless `copy=False`: then they are read-only views of the
// C++ buffers, valid until the next step or reset.
class PyVectorEnv {
 public:
  PyVectorEnv(const std::string& name, int num_envs, py::handle config, bool copy) : copy_(copy) {
    if (num_envs < 1) {
      throw py::value_error("num_envs must be at least 1, got " + std::to_string(num_envs));
    }
    const auto& type = env::EnvironmentRegistry::Global().Get(name, "environment");
    const Json tree = config.is_none() ? Json::object() : ToJson(config, "config");
    std::vector<std::unique_ptr<env::Environment>> envs;
    for (int i = 0; i < num_envs; ++i) envs.push_back(type.factory(tree));
    venv_ = std::make_unique<env::VectorEnv>(std::move(envs));
    const env::Space& obs = venv_->single_observation_space();
    batch_shape_ = {num_envs};
    rows_shape_ = {num_envs};
    for (auto d : obs.shape) batch_shape_.push_back(d);
    obs_dtype_ = NumpyDtype(obs.dtype);
    ended_.resize(static_cast<size_t>(num_envs));
  }

  py::tuple Reset(py::handle seed, py::handle options) {
    RejectOptions(options);
    venv_->Reset(seed.is_none() ? 0 : ParseSeed(seed));
    started_ = true;
    return py::make_tuple(Obs(venv_->observations()), py::dict());
  }

  py::tuple Step(py::handle actions) {
    if (!started_) throw ResetNeeded("VectorEnv: call reset() before step()");
    if (venv_->single_action_space().is_discrete()) {
      StepDiscrete(actions);
    } else {
      StepContinuous(actions);
    }
    return py::make_tuple(Obs(venv_->observations()), Flat(venv_->rewards(), doubles_, 0),
                          Flat(venv_->terminated(), bools_, 1), Flat(venv_->truncated(), bools_, 2),
                          Infos());
  }

  int num_envs() const { return venv_->num_envs(); }
  py::object single_observation_space() const {
    return FromJson(venv_->single_observation_space().ToJson());
  }
  py::object single_action_space() const { return FromJson(venv_->single_action_space().ToJson()); }
  bool copy() const { return copy_; }

 private:
  void StepDiscrete(py::handle actions) {
    const int n = venv_->num_envs();
    const env::Space& space = venv_->single_action_space();
    py::object ints;  // (an empty py::array_t would not be null)
    // Fast path: a C-contiguous int64 array of shape (n,), read in place.
    if (py::isinstance<py::array>(actions)) {
      auto* proxy = py::detail::array_proxy(actions.ptr());
      auto* descr = py::detail::array_descriptor_proxy(proxy->descr);
      if (proxy->nd == 1 && proxy->dimensions[0] == n && descr->kind == 'i' && descr->elsize == 8 &&
          (proxy->flags & py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_) &&
          descr->byteorder != '>') {
        ints = py::reinterpret_borrow<py::object>(actions);
      }
    }
    if (!ints) {
      py::array a = py::array::ensure(actions);
      const char kind = a ? a.dtype().kind() : '?';
      if (!a || (kind != 'i' && kind != 'u')) {
        PyErr_Clear();
        throw py::type_error(
            "VectorEnv.step: actions must be an integer array of shape (" + std::to_string(n) +
            ",), got " + TypeName(actions) +
            (a ? " of dtype " + py::str(py::handle(a.dtype())).cast<std::string>() : ""));
      }
      if (a.ndim() != 1 || a.shape(0) != n) {
        throw py::value_error("VectorEnv.step: actions must have shape (" + std::to_string(n) +
                              ",), got " + py::repr(a.attr("shape")).cast<std::string>());
      }
      ints = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
    }
    const auto* v = reinterpret_cast<const int64_t*>(py::detail::array_proxy(ints.ptr())->data);
    for (int i = 0; i < n; ++i) {  // all checked before any copy steps
      if (v[i] < 0 || v[i] >= space.n) {
        throw py::value_error("VectorEnv.step: action " + std::to_string(v[i]) + " of copy " +
                              std::to_string(i) + " is out of range; valid actions are 0.." +
                              std::to_string(space.n - 1));
      }
    }
    venv_->Step(std::span<const int64_t>(v, static_cast<size_t>(n)));
  }

  void StepContinuous(py::handle actions) {
    const int n = venv_->num_envs();
    const env::Space& space = venv_->single_action_space();
    const auto per_copy = static_cast<size_t>(space.numel());
    auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(actions);
    if (!a || a.ndim() < 1 || a.shape(0) != n ||
        static_cast<size_t>(a.size()) != per_copy * static_cast<size_t>(n)) {
      PyErr_Clear();
      throw py::value_error("VectorEnv.step: actions must be " + std::to_string(n) + " rows of " +
                            std::to_string(per_copy) + " numbers");
    }
    const float* v = a.data();
    for (size_t k = 0; k < per_copy * static_cast<size_t>(n); ++k) {
      if (!std::isfinite(v[k])) {
        throw py::value_error("VectorEnv.step: action of copy " + std::to_string(k / per_copy) +
                              " has a value that is not finite");
      }
    }
    venv_->StepContinuous(std::span<const float>(v, per_copy * static_cast<size_t>(n)));
  }

  py::handle Self() { return py::cast(this, py::return_value_policy::reference); }

  // The batch of observations: a fresh array (one memcpy), or the persistent read-only view.
  py::array Obs(std::span<const std::byte> data) {
    return Batch(data.data(), data.size(), obs_dtype_, batch_shape_, obs_view_);
  }
  template <class T>
  py::array Flat(std::span<const T> data, const py::dtype& dtype, int slot) {
    return Batch(data.data(), data.size_bytes(), dtype, rows_shape_, flat_views_[slot]);
  }
  py::array Batch(const void* data, size_t bytes, const py::dtype& dtype,
                  const std::vector<py::ssize_t>& shape, py::object& view) {
    if (!copy_) {
      if (!view) {
        view = ReadOnlyView(dtype, static_cast<int>(shape.size()), shape.data(), data, Self());
      }
      return py::reinterpret_borrow<py::array>(view);
    }
    py::array out = NewArray(dtype, static_cast<int>(shape.size()), shape.data());
    std::memcpy(out.mutable_data(), data, bytes);
    return out;
  }

  // Gymnasium's same-step autoreset keys, present when some copy's episode ended on this step.
  py::dict Infos() {
    const int n = venv_->num_envs();
    bool any = false;
    for (int i = 0; i < n; ++i) {
      ended_[static_cast<size_t>(i)] = venv_->terminated()[i] || venv_->truncated()[i];
      any = any || ended_[static_cast<size_t>(i)];
    }
    py::dict infos;
    if (!any) return infos;
    auto set = [&](const py::str& key, const py::array& value) {
      PyDict_SetItem(infos.ptr(), key.ptr(), value.ptr());
    };
    set(keys_[0], Batch(ended_.data(), ended_.size(), bools_, rows_shape_, flat_views_[3]));
    set(keys_[1], Batch(venv_->final_observations().data(), venv_->final_observations().size(),
                        obs_dtype_, batch_shape_, final_obs_view_));
    set(keys_[2], Flat(venv_->episode_returns(), doubles_, 4));
    set(keys_[3], Flat(venv_->episode_lengths(), int64s_, 5));
    return infos;
  }

  std::unique_ptr<env::VectorEnv> venv_;
  bool copy_ = true;
  bool started_ = false;
  std::vector<py::ssize_t> batch_shape_;  // (n, *observation shape)
  std::vector<py::ssize_t> rows_shape_;   // (n,)
  py::dtype obs_dtype_;
  py::dtype doubles_ = py::dtype::of<double>();
  py::dtype bools_ = py::dtype::of<bool>();
  py::dtype int64s_ = py::dtype::of<int64_t>();
  std::vector<uint8_t> ended_;
  const py::str keys_[4] = {py::str("_final_observation"), py::str("final_observation"),
                            py::str("episode_return"), py::str("episode_length")};
  // copy=False: views created once over the C++ buffers (their addresses never change).
  py::object obs_view_, final_obs_view_;
  py::object flat_views_[6];
};

py::dict EnvironmentInfo(const std::string& name) {
  const auto& type = env::EnvironmentRegistry::Global().Get(name, "environment");
  py::dict out;
  out["name"] = type.name;
  out["summary"] = type.summary;
  out["action_kind"] = type.action_kind;
  py::list options;
  for (const auto& o : type.cli_options) {
    py::dict d;
    d["flag"] = o.flag;
    d["key"] = o.config_key;
    d["help"] = o.help;
    options.append(d);
  }
  out["cli_options"] = options;
  out["config_keys"] = py::cast(type.config_keys());
  out["default_config"] = FromJson(type.default_config());
  out["shipped_configs"] = py::cast(type.shipped_configs);
  return out;
}

// reset(*, seed=None, options=None) without pybind11's keyword dispatch (an episode of a
// CT-graph lasts a few steps, so resets are frequent).
PyObject* FastEnvReset(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  if (nargs != 0) {
    PyErr_SetString(PyExc_TypeError, "reset() takes keyword arguments only: seed=, options=");
    return nullptr;
  }
  py::handle seed = Py_None, options = Py_None;
  const Py_ssize_t nkw = kwnames == nullptr ? 0 : PyTuple_GET_SIZE(kwnames);
  for (Py_ssize_t i = 0; i < nkw; ++i) {
    const char* key = PyUnicode_AsUTF8(PyTuple_GET_ITEM(kwnames, i));
    if (key != nullptr && std::strcmp(key, "seed") == 0) {
      seed = args[i];
    } else if (key != nullptr && std::strcmp(key, "options") == 0) {
      options = args[i];
    } else {
      PyErr_Format(PyExc_TypeError, "reset() got an unexpected keyword argument '%s'",
                   key == nullptr ? "?" : key);
      return nullptr;
    }
  }
  try {
    auto* instance = reinterpret_cast<py::detail::instance*>(self);
    PyEnv* env = instance->get_value_and_holder().value_ptr<PyEnv>();
    if (env == nullptr) {
      PyErr_SetString(PyExc_TypeError, "the environment was not initialised");
      return nullptr;
    }
    return env->Reset(seed, options).release().ptr();
  } catch (...) {
    TranslateCurrentException();
    return nullptr;
  }
}

PyMethodDef kEnvReset = {
    "reset", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&FastEnvReset)),
    METH_FASTCALL | METH_KEYWORDS, "reset(*, seed=None, options=None) -> (obs, info)"};
PyMethodDef kEnvStep = {
    "step",
    reinterpret_cast<PyCFunction>(
        reinterpret_cast<void (*)()>(&FastUnaryMethod<PyEnv, py::tuple, &PyEnv::Step>)),
    METH_FASTCALL, "step(action) -> (obs, reward, terminated, truncated, info)"};
PyMethodDef kVectorEnvStep = {
    "step",
    reinterpret_cast<PyCFunction>(
        reinterpret_cast<void (*)()>(&FastUnaryMethod<PyVectorEnv, py::tuple, &PyVectorEnv::Step>)),
    METH_FASTCALL, "step(actions) -> (obs, rewards, terminated, truncated, infos), batched"};

}  // namespace

void BindEnvironments(py::module_& m) {
  auto env_class = py::class_<PyEnv>(m, "_Env", py::dynamic_attr())
                       .def(py::init<const std::string&, py::handle>(), py::arg("name"),
                            py::arg("config") = py::none())
                       .def("render", &PyEnv::Render)
                       .def("describe", &PyEnv::Describe)
                       .def("get_state", &PyEnv::GetState)
                       .def("set_state", &PyEnv::SetState, py::arg("state"))
                       .def("distinct_observations", &PyEnv::DistinctObservations)
                       .def_property_readonly("name", &PyEnv::name)
                       .def_property_readonly("config", &PyEnv::config)
                       .def_property_readonly("state_name", &PyEnv::state_name)
                       .def_property_readonly("max_episode_steps", &PyEnv::max_episode_steps)
                       .def_property_readonly("_observation_space", &PyEnv::observation_space)
                       .def_property_readonly("_action_space", &PyEnv::action_space);
  AddFastMethod(env_class, &kEnvStep);
  AddFastMethod(env_class, &kEnvReset);

  auto vector_class =
      py::class_<PyVectorEnv>(m, "_VectorEnv", py::dynamic_attr())
          .def(py::init<const std::string&, int, py::handle, bool>(), py::arg("name"),
               py::arg("num_envs"), py::arg("config") = py::none(), py::arg("copy") = true)
          .def("reset", &PyVectorEnv::Reset, py::kw_only(), py::arg("seed") = py::none(),
               py::arg("options") = py::none())
          .def_property_readonly("num_envs", &PyVectorEnv::num_envs)
          .def_property_readonly("copy", &PyVectorEnv::copy)
          .def_property_readonly("_single_observation_space",
                                 &PyVectorEnv::single_observation_space)
          .def_property_readonly("_single_action_space", &PyVectorEnv::single_action_space);
  AddFastMethod(vector_class, &kVectorEnvStep);

  m.def("environment_names", [] { return env::EnvironmentRegistry::Global().Names(); });
  m.def("environment_info", &EnvironmentInfo, py::arg("name"));
  m.def(
      "derive_seed",
      [](py::handle seed, py::handle stream) {
        return DeriveSeed(ParseSeed(seed), ParseSeed(stream));
      },
      py::arg("seed"), py::arg("stream"));
  m.def("config_root", [] { return cli::ConfigRoot(); });
  m.def(
      "load_yaml", [](const std::string& path) { return FromJson(LoadYamlFile(path)); },
      py::arg("path"));
}

}  // namespace neuromod::python
