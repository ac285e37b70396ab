// `_VectorEnv`: N copies of a C++ environment stepped with one call, with Gymnasium 1.x's vector
// semantics (the rules Python users see are in docs/python.md):
//  - autoreset "next_step" (Gymnasium's default): a copy whose episode ended shows its last
//    observation; on the next step it is reset instead of stepped (its action ignored, reward 0,
//    flags false). "same_step": the copy is reset at once, its last observation and info go to
//    infos["final_obs"] / infos["final_info"] (with the "_final_obs"/"_final_info" masks).
//  - reset(seed=s) resets copy i with seed s + i, reset(seed=[...]) with one seed (or None) per
//    copy, reset() continues every copy's stream (a copy never reset draws an OS seed, or takes
//    default_seed + i); options={"reset_mask": bool array} resets only those copies.
//  - infos carry each copy's info (`state` as an object array with its `_state` mask), as
//    gymnasium.vector.SyncVectorEnv merges them, so both give the same results step for step.
// The copies are stepped here rather than through env::VectorEnv (whose same-step rule is what
// the C++ learners train with): the Gymnasium-facing modes belong to the bindings.
#include <cmath>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "convert.h"
#include "env_helpers.h"
#include "neuromod/env/registry.h"

namespace neuromod::python {
namespace {

// Interned Python strings for the few state names the copies report.
class InternedNames {
 public:
  PyObject* Get(std::string_view name) {
    for (auto& [n, s] : cache_) {
      if (n == name) return s.ptr();
    }
    cache_.emplace_back(std::string(name), py::str(std::string(name)));
    return cache_.back().second.ptr();
  }

 private:
  std::vector<std::pair<std::string, py::object>> cache_;
};

class PyVectorEnv {
 public:
  PyVectorEnv(const std::string& name, int num_envs, py::handle config, bool copy,
              const std::string& autoreset, py::handle default_seed, bool states)
      : copy_(copy), states_(states) {
    if (num_envs < 1) {
      throw py::value_error("num_envs must be at least 1, got " + std::to_string(num_envs));
    }
    if (autoreset != "next_step" && autoreset != "same_step") {
      throw py::value_error("autoreset_mode '" + autoreset +
                            "' is not supported; use 'next_step' or 'same_step'");
    }
    same_step_ = autoreset == "same_step";
    if (!default_seed.is_none()) default_seed_ = ParseSeed(default_seed);
    const auto& type = env::EnvironmentRegistry::Global().Get(name, "environment");
    const Json tree = config.is_none() ? Json::object() : ToJson(config, "config");
    for (int i = 0; i < num_envs; ++i) envs_.push_back(type.factory(tree));
    const env::Space& obs = envs_[0]->observation_space();
    obs_bytes_ = obs.bytes();
    const auto n = static_cast<size_t>(num_envs);
    obs_.assign(n * obs_bytes_, std::byte{0});
    final_obs_.assign(n * obs_bytes_, std::byte{0});
    rewards_.assign(n, 0.0);
    terminated_.assign(n, 0);
    truncated_.assign(n, 0);
    pending_.assign(n, 0);
    started_.assign(n, 0);
    ended_.assign(n, 0);
    all_true_.assign(n, 1);
    final_states_.assign(n, nullptr);
    action_values_.resize(static_cast<size_t>(envs_[0]->action_space().numel()));
    batch_shape_ = {num_envs};
    rows_shape_ = {num_envs};
    single_shape_ = Shape(obs);
    for (auto d : obs.shape) batch_shape_.push_back(d);
    obs_dtype_ = NumpyDtype(obs.dtype);
  }
  PyVectorEnv(const PyVectorEnv&) = delete;
  PyVectorEnv& operator=(const PyVectorEnv&) = delete;

  py::tuple Reset(py::handle seed, py::handle options) {
    const int n = num_envs();
    std::vector<uint8_t> mask(static_cast<size_t>(n), 1);
    if (!options.is_none()) {
      if (!PyDict_Check(options.ptr()))
        throw py::type_error("reset options must be a dict or None");
      py::dict rest = py::reinterpret_borrow<py::dict>(options).attr("copy")();
      if (rest.contains("reset_mask")) {
        auto m = py::array::ensure(rest["reset_mask"]);
        if (!m || m.dtype().kind() != 'b' || m.ndim() != 1 || m.shape(0) != n) {
          PyErr_Clear();
          throw py::value_error("reset options: reset_mask must be a bool array of shape (" +
                                std::to_string(n) + ",)");
        }
        auto b = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(m);
        bool any = false;
        for (int i = 0; i < n; ++i) {
          mask[static_cast<size_t>(i)] = b.at(i);
          any = any || b.at(i);
        }
        if (!any) throw py::value_error("reset options: reset_mask selects no copy");
        PyDict_DelItemString(rest.ptr(), "reset_mask");
      }
      RejectOptions(rest);
    }
    const std::vector<std::optional<uint64_t>> seeds = Seeds(seed);
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<size_t>(i);
      if (!mask[k]) continue;
      if (!seeds[k] && !started_[k]) {
        envs_[k]->Reset(default_seed_ ? *default_seed_ + k : EntropySeed(), Slot(obs_, k));
      } else if (seeds[k]) {
        envs_[k]->Reset(*seeds[k], Slot(obs_, k));
      } else {
        envs_[k]->Reset(Slot(obs_, k));
      }
      started_[k] = 1;
      pending_[k] = terminated_[k] = truncated_[k] = 0;
    }
    py::dict infos;
    AddStates(infos, mask);
    return py::make_tuple(Obs(), std::move(infos));
  }

  py::tuple Step(py::handle actions) {
    for (auto s : started_) {
      if (!s) throw ResetNeeded("VectorEnv: call reset() before step()");
    }
    if (envs_[0]->action_space().is_discrete()) {
      const int64_t* v = DiscreteActions(actions);
      StepAll([&](size_t i) { return env::Action::Discrete(v[i]); });
    } else {
      const float* v = ContinuousActions(actions);
      const size_t dim = action_values_.size();
      StepAll([&](size_t i) {
        return env::Action::Continuous(std::span<const float>(v + i * dim, dim));
      });
    }
    held_actions_ = py::object();
    py::dict infos;
    if (same_step_) AddFinals(infos);
    AddStates(infos, all_true_);
    return py::make_tuple(Obs(), Flat(rewards_, doubles_, 0), Flat(terminated_, bools_, 1),
                          Flat(truncated_, bools_, 2), std::move(infos));
  }

  // One picture per copy (render_mode="rgb_array").
  py::tuple Render() const {
    py::tuple out(envs_.size());
    for (size_t i = 0; i < envs_.size(); ++i) {
      out[i] = RenderPicture(*envs_[i], {obs_.data() + i * obs_bytes_, obs_bytes_});
    }
    return out;
  }

  int num_envs() const { return static_cast<int>(envs_.size()); }
  py::object single_observation_space() const {
    return FromJson(envs_[0]->observation_space().ToJson());
  }
  py::object single_action_space() const { return FromJson(envs_[0]->action_space().ToJson()); }
  bool copy() const { return copy_; }
  std::string autoreset_mode() const { return same_step_ ? "same_step" : "next_step"; }

  // Everything pickling needs on top of the constructor's arguments.
  py::dict PickleState() const {
    py::list copies;
    for (const auto& e : envs_) copies.append(FromJson(e->GetState()));
    py::dict d;
    d["copies"] = copies;
    d["obs"] = py::bytes(reinterpret_cast<const char*>(obs_.data()), obs_.size());
    d["rewards"] = py::cast(rewards_);
    d["terminated"] = py::cast(terminated_);
    d["truncated"] = py::cast(truncated_);
    d["pending"] = py::cast(pending_);
    d["started"] = py::cast(started_);
    return d;
  }
  void RestorePickleState(py::dict d) {
    const auto copies = d["copies"].cast<py::list>();
    if (copies.size() != envs_.size()) {
      throw py::value_error("VectorEnv: pickled state has " + std::to_string(copies.size()) +
                            " copies; this VectorEnv has " + std::to_string(envs_.size()));
    }
    for (size_t i = 0; i < envs_.size(); ++i) envs_[i]->SetState(ToJson(copies[i], "state"));
    const std::string obs = d["obs"].cast<std::string>();
    if (obs.size() != obs_.size()) throw py::value_error("VectorEnv: pickled observation size");
    std::memcpy(obs_.data(), obs.data(), obs.size());
    rewards_ = d["rewards"].cast<std::vector<double>>();
    terminated_ = d["terminated"].cast<std::vector<uint8_t>>();
    truncated_ = d["truncated"].cast<std::vector<uint8_t>>();
    pending_ = d["pending"].cast<std::vector<uint8_t>>();
    started_ = d["started"].cast<std::vector<uint8_t>>();
  }

 private:
  std::span<std::byte> Slot(std::vector<std::byte>& buffer, size_t i) {
    return {buffer.data() + i * obs_bytes_, obs_bytes_};
  }

  std::vector<std::optional<uint64_t>> Seeds(py::handle seed) const {
    const auto n = envs_.size();
    std::vector<std::optional<uint64_t>> out(n);
    if (seed.is_none()) return out;
    if (PyList_Check(seed.ptr()) || PyTuple_Check(seed.ptr()) || py::isinstance<py::array>(seed)) {
      const py::list seeds = py::list(py::reinterpret_borrow<py::object>(seed));
      if (seeds.size() != n) {
        throw py::value_error("VectorEnv.reset: " + std::to_string(seeds.size()) +
                              " seeds given for " + std::to_string(n) + " copies");
      }
      for (size_t i = 0; i < n; ++i) {
        if (!seeds[i].is_none()) out[i] = ParseSeed(seeds[i]);
      }
      return out;
    }
    const uint64_t base = ParseSeed(seed);
    if (base > UINT64_MAX - (n - 1)) {
      throw py::value_error("VectorEnv.reset: seed " + std::to_string(base) + " + " +
                            std::to_string(n - 1) + " does not fit in 64 bits");
    }
    for (size_t i = 0; i < n; ++i) out[i] = base + i;
    return out;
  }

  template <class MakeAction>
  void StepAll(MakeAction make_action) {
    for (size_t i = 0; i < envs_.size(); ++i) {
      ended_[i] = 0;
      if (pending_[i]) {  // next-step autoreset
        envs_[i]->Reset(Slot(obs_, i));
        pending_[i] = 0;
        rewards_[i] = 0.0;
        terminated_[i] = truncated_[i] = 0;
        continue;
      }
      const env::StepResult r = envs_[i]->Step(make_action(i), Slot(obs_, i));
      rewards_[i] = r.reward;
      terminated_[i] = r.terminated;
      truncated_[i] = r.truncated;
      if (!r.done()) continue;
      if (same_step_) {
        ended_[i] = 1;
        std::memcpy(final_obs_.data() + i * obs_bytes_, obs_.data() + i * obs_bytes_, obs_bytes_);
        final_states_[i] = StateOf(i);
        envs_[i]->Reset(Slot(obs_, i));
      } else {
        pending_[i] = 1;
      }
    }
  }

  const int64_t* DiscreteActions(py::handle actions) {
    const int n = num_envs();
    const env::Space& space = envs_[0]->action_space();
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
    held_actions_ = ints;
    const auto* v = reinterpret_cast<const int64_t*>(py::detail::array_proxy(ints.ptr())->data);
    for (int i = 0; i < n; ++i) {  // all checked before any copy steps
      if (v[i] < 0 || v[i] >= space.n) {
        throw py::value_error("VectorEnv.step: action " + std::to_string(v[i]) + " of copy " +
                              std::to_string(i) + " is out of range; valid actions are 0.." +
                              std::to_string(space.n - 1));
      }
    }
    return v;
  }

  const float* ContinuousActions(py::handle actions) {
    const int n = num_envs();
    const auto per_copy = action_values_.size();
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
    held_actions_ = a;
    return v;
  }

  PyObject* StateOf(size_t i) {
    const std::string_view s = envs_[i]->state_name();
    return s.empty() ? nullptr : names_.Get(s);
  }

  // infos["state"] (an object array) and infos["_state"] for the copies in `mask` that name a
  // state, as SyncVectorEnv merges the copies' {"state": ...} infos.
  void AddStates(py::dict& infos, const std::vector<uint8_t>& mask) {
    if (!states_) return;
    const auto n = envs_.size();
    std::vector<PyObject*> states(n, nullptr);
    bool any = false;
    for (size_t i = 0; i < n; ++i) {
      if (mask[i]) states[i] = StateOf(i);
      any = any || states[i] != nullptr;
    }
    if (any) SetObjects(infos, state_key_, state_mask_key_, states);
  }

  // Same-step autoreset: final_obs / final_info (the ended copies' last observation and info).
  void AddFinals(py::dict& infos) {
    const auto n = envs_.size();
    bool any = false;
    for (size_t i = 0; i < n; ++i) any = any || ended_[i];
    if (!any) return;
    std::vector<PyObject*> finals(n, nullptr);
    std::vector<py::object> keep;
    std::vector<PyObject*> states(n, nullptr);
    bool any_state = false;
    for (size_t i = 0; i < n; ++i) {
      if (!ended_[i]) continue;
      py::array o =
          NewArray(obs_dtype_, static_cast<int>(single_shape_.size()), single_shape_.data());
      std::memcpy(o.mutable_data(), final_obs_.data() + i * obs_bytes_, obs_bytes_);
      finals[i] = o.ptr();
      keep.push_back(std::move(o));
      states[i] = final_states_[i];
      any_state = any_state || states[i] != nullptr;
    }
    SetObjects(infos, final_obs_key_, final_obs_mask_key_, finals);
    py::dict final_info;
    if (any_state) SetObjects(final_info, state_key_, state_mask_key_, states);
    PyDict_SetItem(infos.ptr(), final_info_key_.ptr(), final_info.ptr());
    PyDict_SetItem(infos.ptr(), final_info_mask_key_.ptr(), Mask(ended_).ptr());
  }

  // infos[key] = object array of `values` (None where null), infos[mask_key] = where set.
  void SetObjects(py::dict& infos, const py::str& key, const py::str& mask_key,
                  const std::vector<PyObject*>& values) {
    const auto n = values.size();
    py::array objects = NewArray(objects_, 1, rows_shape_.data());
    auto** data = static_cast<PyObject**>(objects.mutable_data());
    std::vector<uint8_t> mask(n);
    for (size_t i = 0; i < n; ++i) {
      PyObject* v = values[i] != nullptr ? values[i] : Py_None;
      Py_INCREF(v);
      Py_XDECREF(data[i]);
      data[i] = v;
      mask[i] = values[i] != nullptr;
    }
    PyDict_SetItem(infos.ptr(), key.ptr(), objects.ptr());
    PyDict_SetItem(infos.ptr(), mask_key.ptr(), Mask(mask).ptr());
  }

  py::array Mask(const std::vector<uint8_t>& mask) {
    py::array out = NewArray(bools_, 1, rows_shape_.data());
    std::memcpy(out.mutable_data(), mask.data(), mask.size());
    return out;
  }

  py::handle Self() { return py::cast(this, py::return_value_policy::reference); }

  // The batch of observations: a fresh array (one memcpy), or the persistent read-only view.
  py::array Obs() { return Batch(obs_.data(), obs_.size(), obs_dtype_, batch_shape_, obs_view_); }
  template <class T>
  py::array Flat(const std::vector<T>& data, const py::dtype& dtype, int slot) {
    return Batch(data.data(), data.size() * sizeof(T), dtype, rows_shape_, flat_views_[slot]);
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

  std::vector<std::unique_ptr<env::Environment>> envs_;
  size_t obs_bytes_ = 0;
  bool copy_ = true;
  bool states_ = true;  // per-copy `state` infos (state_infos=False drops them: fastest)
  bool same_step_ = false;
  std::optional<uint64_t> default_seed_;
  // The C++ buffers (addresses never change, so copy=False views stay valid).
  std::vector<std::byte> obs_, final_obs_;
  std::vector<double> rewards_;
  std::vector<uint8_t> terminated_, truncated_;
  std::vector<uint8_t> pending_;  // next-step: reset on the next step
  std::vector<uint8_t> started_;  // reset at least once
  std::vector<uint8_t> ended_;    // same-step: ended on this step
  std::vector<uint8_t> all_true_;
  std::vector<PyObject*> final_states_;  // interned, owned by names_
  std::vector<float> action_values_;
  py::object held_actions_;                // the converted actions, alive while stepping
  std::vector<py::ssize_t> batch_shape_;   // (n, *observation shape)
  std::vector<py::ssize_t> rows_shape_;    // (n,)
  std::vector<py::ssize_t> single_shape_;  // the observation shape
  py::dtype obs_dtype_;
  py::dtype doubles_ = py::dtype::of<double>();
  py::dtype bools_ = py::dtype::of<bool>();
  py::dtype objects_ = py::dtype("O");
  InternedNames names_;
  const py::str state_key_ = py::str("state"), state_mask_key_ = py::str("_state");
  const py::str final_obs_key_ = py::str("final_obs"), final_obs_mask_key_ = py::str("_final_obs");
  const py::str final_info_key_ = py::str("final_info"),
                final_info_mask_key_ = py::str("_final_info");
  py::object obs_view_;
  py::object flat_views_[3];
};

PyMethodDef kVectorEnvStep = {
    "step",
    reinterpret_cast<PyCFunction>(
        reinterpret_cast<void (*)()>(&FastUnaryMethod<PyVectorEnv, py::tuple, &PyVectorEnv::Step>)),
    METH_FASTCALL,
    "step($self, actions, /)\n--\n\n"
    "Steps every copy -> (obs, rewards, terminated, truncated, infos), batched."};

}  // namespace

void BindVectorEnv(py::module_& m) {
  auto vector_class =
      py::class_<PyVectorEnv>(m, "_VectorEnv", py::dynamic_attr())
          .def(py::init<const std::string&, int, py::handle, bool, const std::string&, py::handle,
                        bool>(),
               py::arg("name"), py::arg("num_envs"), py::arg("config") = py::none(),
               py::arg("copy") = true, py::arg("autoreset_mode") = "next_step",
               py::arg("default_seed") = py::none(), py::arg("state_infos") = true)
          .def("reset", Checked(&PyVectorEnv::Reset), py::kw_only(), py::arg("seed") = py::none(),
               py::arg("options") = py::none())
          .def("render", Checked(&PyVectorEnv::Render))
          .def("_pickle_state", Checked(&PyVectorEnv::PickleState))
          .def("_restore_pickle_state", Checked(&PyVectorEnv::RestorePickleState))
          .def_property_readonly("num_envs", Checked(&PyVectorEnv::num_envs))
          .def_property_readonly("copy", Checked(&PyVectorEnv::copy))
          .def_property_readonly("_autoreset_mode", Checked(&PyVectorEnv::autoreset_mode))
          .def_property_readonly("_single_observation_space",
                                 Checked(&PyVectorEnv::single_observation_space))
          .def_property_readonly("_single_action_space",
                                 Checked(&PyVectorEnv::single_action_space));
  AddFastMethod(vector_class, &kVectorEnvStep);
}

}  // namespace neuromod::python
