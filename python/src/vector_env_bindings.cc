// `_VectorEnv`: N copies of a C++ environment in one env::VectorEnv, stepped with one call
// (the rules Python users see are in env_bindings.cc and docs/python.md).
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "convert.h"
#include "env_helpers.h"
#include "neuromod/env/registry.h"
#include "neuromod/env/vector_env.h"

namespace neuromod::python {
namespace {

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

PyMethodDef kVectorEnvStep = {
    "step",
    reinterpret_cast<PyCFunction>(
        reinterpret_cast<void (*)()>(&FastUnaryMethod<PyVectorEnv, py::tuple, &PyVectorEnv::Step>)),
    METH_FASTCALL, "step(actions) -> (obs, rewards, terminated, truncated, infos), batched"};

}  // namespace

void BindVectorEnv(py::module_& m) {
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
}

}  // namespace neuromod::python
