// The C++ environments seen from Python: `_Env` (one instance, Gymnasium's reset/step
// signatures, inspectable) and `_VectorEnv` (vector_env_bindings.cc). The pure-Python layer
// (neuromod/env.py) adds the spaces, `spec`, `np_random`, pickling and the Gymnasium base class;
// stepping stays here, so a step costs one C++ call.
//
// Rules a Python user sees: observations are fresh numpy arrays of the C++ dtype (uint8 images
// stay uint8); `step` before the first `reset`, or after an episode ended, raises ResetNeeded;
// an action of the wrong type raises TypeError, one out of range or of the wrong shape
// ValueError — checked before anything is stepped, so a bad batch leaves every copy unchanged.
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "convert.h"
#include "env_helpers.h"
#include "neuromod/cli/commands.h"
#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/rng.h"
#include "neuromod/env/registry.h"
#include "neuromod/env/vector_env.h"

namespace neuromod::python {
namespace {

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
  PyEnv(const std::string& name, py::handle config, py::handle default_seed) : name_(name) {
    if (!default_seed.is_none()) default_seed_ = ParseSeed(default_seed);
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
    if (!seed.is_none() || !started_) {
      // A fresh environment reset without a seed draws one from the OS (Gymnasium's rule), or
      // takes the default seed it was made with (deterministic runs).
      seed_ = !seed.is_none() ? ParseSeed(seed) : default_seed_ ? *default_seed_ : EntropySeed();
      ++seed_epoch_;
      env_->Reset(seed_, out);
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

  // The current observation as an H×W×3 uint8 picture (see RenderPicture).
  py::array Render() const { return RenderPicture(*env_, last_obs_); }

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
  // The seed of the last seeded reset (explicit, default or drawn) and how many there were: the
  // Python layer's `np_random` follows them.
  py::object seed() const { return seed_epoch_ ? py::object(py::int_(seed_)) : py::none(); }
  int64_t seed_epoch() const { return seed_epoch_; }

  // Everything pickling needs on top of the constructor's arguments.
  py::dict PickleState() const {
    py::dict d;
    d["env"] = FromJson(env_->GetState());
    d["started"] = started_;
    d["episode_over"] = episode_over_;
    d["obs"] = py::bytes(reinterpret_cast<const char*>(last_obs_.data()), last_obs_.size());
    d["seed"] = seed();
    d["seed_epoch"] = seed_epoch_;
    return d;
  }
  void RestorePickleState(py::dict d) {
    env_->SetState(ToJson(d["env"], "state"));
    const std::string obs = d["obs"].cast<std::string>();
    if (obs.size() != last_obs_.size()) {
      throw py::value_error("environment '" + name_ + "': pickled observation has " +
                            std::to_string(obs.size()) + " bytes; expected " +
                            std::to_string(last_obs_.size()));
    }
    std::memcpy(last_obs_.data(), obs.data(), obs.size());
    started_ = d["started"].cast<bool>();
    episode_over_ = d["episode_over"].cast<bool>();
    seed_ = d["seed"].is_none() ? 0 : ParseSeed(d["seed"]);
    seed_epoch_ = d["seed_epoch"].cast<int64_t>();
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
  std::optional<uint64_t> default_seed_;
  uint64_t seed_ = 0;
  int64_t seed_epoch_ = 0;
  StateNames states_;
  py::str state_key_ = py::str("state");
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
    return ObjectOf<PyEnv>(py::handle(self))->Reset(seed, options).release().ptr();
  } catch (...) {
    TranslateCurrentException();
    return nullptr;
  }
}

// The docstrings open with CPython's text-signature block, so that inspect.signature (which
// Gymnasium's environment checkers call) sees the real parameters of these C functions.
PyMethodDef kEnvReset = {
    "reset", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&FastEnvReset)),
    METH_FASTCALL | METH_KEYWORDS,
    "reset($self, /, *, seed=None, options=None)\n--\n\n"
    "Starts an episode -> (obs, info). With a seed the environment's generator is reseeded; "
    "without one the episode continues its stream (a fresh environment draws its seed from the "
    "OS unless made with default_seed=)."};
PyMethodDef kEnvStep = {"step",
                        reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(
                            &FastUnaryMethod<PyEnv, py::tuple, &PyEnv::Step>)),
                        METH_FASTCALL,
                        "step($self, action, /)\n--\n\n"
                        "One step -> (obs, reward, terminated, truncated, info)."};
}  // namespace

void BindEnvironments(py::module_& m) {
  auto env_class =
      py::class_<PyEnv>(m, "_Env", py::dynamic_attr())
          .def(py::init<const std::string&, py::handle, py::handle>(), py::arg("name"),
               py::arg("config") = py::none(), py::arg("default_seed") = py::none())
          .def("render", Checked(&PyEnv::Render))
          .def("describe", Checked(&PyEnv::Describe))
          .def("get_state", Checked(&PyEnv::GetState))
          .def("set_state", Checked(&PyEnv::SetState), py::arg("state"))
          .def("distinct_observations", Checked(&PyEnv::DistinctObservations))
          .def("_pickle_state", Checked(&PyEnv::PickleState))
          .def("_restore_pickle_state", Checked(&PyEnv::RestorePickleState))
          .def_property_readonly("_seed", Checked(&PyEnv::seed))
          .def_property_readonly("_seed_epoch", Checked(&PyEnv::seed_epoch))
          .def_property_readonly("name", Checked(&PyEnv::name))
          .def_property_readonly("config", Checked(&PyEnv::config))
          .def_property_readonly("state_name", Checked(&PyEnv::state_name))
          .def_property_readonly("max_episode_steps", Checked(&PyEnv::max_episode_steps))
          .def_property_readonly("_observation_space", Checked(&PyEnv::observation_space))
          .def_property_readonly("_action_space", Checked(&PyEnv::action_space));
  AddFastMethod(env_class, &kEnvStep);
  AddFastMethod(env_class, &kEnvReset);

  BindVectorEnv(m);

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
