// C++ learners on Python environments: the environment "python" is an env::Environment whose
// reset/step call back into a Python object, so the curriculum machinery (PPO, masks, EWC,
// evaluation, checkpoints, reports) trains on any Gymnasium-style environment a user has in
// Python — Meta-World/Continual World, ProcGen, ... (thesis Ch. 5's benchmarks beyond CT-graph
// and Minigrid).
//
// Its config is {"factory": NAME}: NAME is a task registered from Python (neuromod.lifelong.run
// registers one per task for the run's duration). Each instance calls the factory once and then
// talks to the adapter object it returns (neuromod/lifelong.py `_TaskAdapter`):
//   describe() -> {"observation_space": <space JSON>, "action_space": ..., "max_episode_steps"}
//   reset(seed or None) -> observation array;  step(action) -> (obs, reward, terminated, truncated)
//   get_state() / set_state(state)  (optional: mid-task checkpoints)
// The GIL is taken only inside these calls; the learners run with it released. A Python
// exception becomes a RuntimeFailure naming the task, so the run fails cleanly with its last
// checkpoint kept.
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "convert.h"
#include "neuromod/core/error.h"
#include "neuromod/core/strings.h"
#include "neuromod/env/registry.h"

namespace neuromod::python {
namespace {

// Task name -> Python callable returning an adapter. Never destroyed (no Python calls at exit).
struct TaskTable {
  std::mutex mutex;
  std::map<std::string, py::object> factories;
};
TaskTable& Tasks() {
  static TaskTable* table = new TaskTable();
  return *table;
}

std::vector<std::string> TaskNames() {
  std::lock_guard<std::mutex> lock(Tasks().mutex);
  std::vector<std::string> names;
  for (const auto& [n, f] : Tasks().factories) names.push_back(n);
  return names;
}

std::string NamesOrNone(const std::vector<std::string>& items) {
  return items.empty() ? "none" : Join(items, ", ");
}

// The task a config names, checked against the registered tasks (ConfigError otherwise).
std::string TaskOf(const Json& config) {
  if (config.is_null())
    throw ConfigError("config key 'factory': missing; registered Python tasks: " +
                      NamesOrNone(TaskNames()));
  if (!config.is_object())
    throw ConfigError("environment 'python': config must be a mapping {factory: NAME}");
  for (const auto& [k, v] : config.items()) {
    if (k != "factory")
      throw ConfigError("config key '" + k + "': unknown key; valid keys: factory");
  }
  if (!config.contains("factory") || !config["factory"].is_string()) {
    throw ConfigError("config key 'factory': expected the name of a Python task; registered: " +
                      NamesOrNone(TaskNames()));
  }
  const auto name = config["factory"].get<std::string>();
  std::lock_guard<std::mutex> lock(Tasks().mutex);
  if (!Tasks().factories.contains(name)) {
    std::vector<std::string> names;
    for (const auto& [n, f] : Tasks().factories) names.push_back(n);
    throw ConfigError("config key 'factory': '" + name + "' is not a registered Python task (" +
                      NamesOrNone(names) +
                      "); Python tasks exist while neuromod.lifelong.run (or load_agent with "
                      "tasks=) runs");
  }
  return name;
}

std::vector<double> Bounds(const Json& value, double infinity) {
  std::vector<double> out;
  auto one = [&](const Json& v) { return v.is_null() ? infinity : v.get<double>(); };
  if (value.is_array()) {
    for (const auto& v : value) out.push_back(one(v));
  } else {
    out.push_back(one(value));
  }
  return out;
}

env::Space SpaceFromJson(const Json& j, const std::string& where) {
  try {
    if (j.at("type") == "discrete") return env::Space::Discrete(j.at("n").get<int64_t>());
    const auto dtype = j.at("dtype") == "uint8" ? env::DType::kUInt8 : env::DType::kFloat32;
    return env::Space::Box(j.at("shape").get<std::vector<int64_t>>(), dtype,
                           Bounds(j.at("low"), -std::numeric_limits<double>::infinity()),
                           Bounds(j.at("high"), std::numeric_limits<double>::infinity()));
  } catch (const std::exception& e) {
    throw RuntimeFailure(where + ": unusable space description " + j.dump() + ": " + e.what());
  }
}

class PythonEnvironment : public env::Environment {
 public:
  explicit PythonEnvironment(const std::string& task) : name_("python:" + task) {
    py::gil_scoped_acquire gil;
    Call("create", [&] {
      py::object factory;
      {
        std::lock_guard<std::mutex> lock(Tasks().mutex);
        factory = Tasks().factories.at(task);
      }
      adapter_ = factory();
      const Json d = ToJson(adapter_.attr("describe")(), "describe()");
      observation_space_ = SpaceFromJson(d.at("observation_space"), name_);
      action_space_ = SpaceFromJson(d.at("action_space"), name_);
      if (d.contains("max_episode_steps") && d["max_episode_steps"].is_number_integer()) {
        max_episode_steps_ = d["max_episode_steps"].get<int64_t>();
      }
    });
  }

  ~PythonEnvironment() override {
    py::gil_scoped_acquire gil;
    adapter_ = py::object();
  }

  std::string_view name() const override { return name_; }
  const env::Space& observation_space() const override { return observation_space_; }
  const env::Space& action_space() const override { return action_space_; }
  std::optional<int64_t> max_episode_steps() const override { return max_episode_steps_; }

  void Reset(uint64_t seed, std::span<std::byte> obs) override {
    py::gil_scoped_acquire gil;
    Call("reset", [&] { CopyObservation(adapter_.attr("reset")(py::int_(seed)), obs); });
  }
  void Reset(std::span<std::byte> obs) override {
    py::gil_scoped_acquire gil;
    Call("reset", [&] { CopyObservation(adapter_.attr("reset")(py::none()), obs); });
  }

  env::StepResult Step(const env::Action& action, std::span<std::byte> obs) override {
    ValidateAction(action);
    env::StepResult r;
    py::gil_scoped_acquire gil;
    Call("step", [&] {
      py::object a;
      if (action_space_.is_discrete()) {
        a = py::int_(action.index);
      } else {
        py::array_t<float> values(
            std::vector<py::ssize_t>(action_space_.shape.begin(), action_space_.shape.end()));
        std::copy(action.values.begin(), action.values.end(), values.mutable_data());
        a = values;
      }
      const py::tuple out = adapter_.attr("step")(a);
      CopyObservation(out[0], obs);
      r.reward = out[1].cast<double>();
      r.terminated = out[2].cast<bool>();
      r.truncated = out[3].cast<bool>();
    });
    return r;
  }

  nlohmann::json GetState() const override {
    py::gil_scoped_acquire gil;
    if (!py::hasattr(adapter_, "get_state")) {
      throw RuntimeFailure(
          "environment '" + name_ +
          "' has no get_state(): a mid-task checkpoint (checkpoint_interval, or a stop) needs "
          "get_state()/set_state(state) on the Python environment; the checkpoint of the last "
          "task boundary is kept and a resume continues from there");
    }
    Json state;
    Call("get_state", [&] { state = ToJson(adapter_.attr("get_state")(), "get_state()"); });
    return state;
  }

  void SetState(const nlohmann::json& state) override {
    py::gil_scoped_acquire gil;
    if (!py::hasattr(adapter_, "set_state")) {
      throw RuntimeFailure("environment '" + name_ + "' has no set_state(state)");
    }
    Call("set_state", [&] { adapter_.attr("set_state")(FromJson(state)); });
  }

 private:
  // Runs `body` (GIL held) and turns a Python exception into a RuntimeFailure naming the task.
  template <class F>
  void Call(const char* what, F&& body) const {
    try {
      body();
    } catch (py::error_already_set& e) {
      throw RuntimeFailure("environment '" + name_ + "': Python " + what + "() raised " +
                           std::string(e.what()));
    } catch (const py::cast_error& e) {
      throw RuntimeFailure("environment '" + name_ + "': Python " + what +
                           "() returned a value of the wrong type: " + e.what());
    }
  }

  void CopyObservation(py::handle value, std::span<std::byte> obs) const {
    const auto array = py::array::ensure(value, py::array::c_style);
    if (!array || static_cast<size_t>(array.nbytes()) != obs.size()) {
      PyErr_Clear();
      throw RuntimeFailure("environment '" + name_ + "': the observation has " +
                           (array ? std::to_string(array.nbytes()) : std::string("no")) +
                           " bytes; its observation space needs " + std::to_string(obs.size()));
    }
    std::memcpy(obs.data(), array.data(), obs.size());
  }

  std::string name_;
  py::object adapter_;
  env::Space observation_space_;
  env::Space action_space_;
  std::optional<int64_t> max_episode_steps_;
};

env::EnvironmentType PythonEnvironmentType() {
  env::EnvironmentType t;
  t.name = "python";
  t.summary = "a Python environment (neuromod.lifelong.run tasks); config {factory: NAME}";
  t.action_kind = "discrete";  // or continuous: whatever the Python environment's space is
  t.default_config = [] { return Json{{"factory", ""}}; };
  t.config_keys = [] { return std::vector<std::string>{"factory"}; };
  t.factory = [](const Json& config) -> std::unique_ptr<env::Environment> {
    return std::make_unique<PythonEnvironment>(TaskOf(config));
  };
  t.resolve = [](const Json& config) { return Json{{"factory", TaskOf(config)}}; };
  return t;
}

}  // namespace

void BindLifelong(py::module_& m) {
  m.def(
      "_set_python_tasks",
      [](py::dict factories) {
        std::map<std::string, py::object> table;
        for (auto item : factories) {
          table[item.first.cast<std::string>()] = py::reinterpret_borrow<py::object>(item.second);
        }
        std::map<std::string, py::object> old;
        {
          std::lock_guard<std::mutex> lock(Tasks().mutex);
          old.swap(Tasks().factories);
          Tasks().factories = std::move(table);
        }
      },
      py::arg("factories"),
      "Replaces the Python tasks the 'python' environment can build ({name: adapter factory}).");
  m.def("_python_tasks", &TaskNames);
}

}  // namespace neuromod::python

NEUROMOD_REGISTER_ENVIRONMENT(::neuromod::python::PythonEnvironmentType());
