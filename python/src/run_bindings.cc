// Runs, reports and trained agents from Python.
//
// `_run(args, progress)` is the CLI's `neuromod run` flow itself (cli/run_command.cc: strict
// options, resolve before writing, run-directory rules, checkpoints, statuses, the kind's report),
// run with the GIL released. Nothing reaches the process's stdout/stderr from C++ meanwhile: what
// the CLI would print (the report, failure notes) is captured and returned, and progress lines go
// to the Python callable `progress` (or nowhere). During the run SIGINT/SIGTERM only request a
// clean stop (the runs finish their iteration, checkpoint and return); Python's own handlers are
// put back afterwards and the caller raises KeyboardInterrupt. `_report(dirs, ...)` is the kind's
// report; `_Agent` reloads a curriculum run's checkpointed agent (as `--eval-only` does) and acts
// for a chosen task.
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <streambuf>
#include <string>
#include <vector>

#include "convert.h"
#include "neuromod/cli/commands.h"
#include "neuromod/core/config_io.h"
#include "neuromod/core/error.h"
#include "neuromod/core/progress.h"
#include "neuromod/env/registry.h"
#include "neuromod/experiment/experiment.h"
#include "neuromod/experiment/interrupt.h"
#include "neuromod/experiment/run_checkpoint.h"
#include "neuromod/lifelong/agent.h"
#include "neuromod/lifelong/curriculum.h"
#include "neuromod/lifelong/curriculum_run.h"

namespace neuromod::python {
namespace {
namespace fs = std::filesystem;

extern "C" void RequestStopOnSignal(int signal) {
  if (!experiment::StopRequested()) experiment::RequestStop(signal);
}

// Replaces the SIGINT/SIGTERM handlers for its lifetime: a signal requests a clean stop (a second
// one is ignored: the runs are already stopping), then the interpreter's handlers come back.
class StopSignalScope {
 public:
  StopSignalScope() {
    experiment::InstallStopHandlers();  // once per process; replaced below for this scope
    experiment::ClearStopRequest();
    struct sigaction action {};
    action.sa_handler = RequestStopOnSignal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_int_);
    sigaction(SIGTERM, &action, &previous_term_);
  }
  ~StopSignalScope() {
    sigaction(SIGINT, &previous_int_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
  }
  StopSignalScope(const StopSignalScope&) = delete;
  StopSignalScope& operator=(const StopSignalScope&) = delete;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

// A stream buffer collecting text from any thread (std::cout/std::cerr during a run).
class CaptureBuffer : public std::streambuf {
 public:
  std::string Take() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return std::exchange(text_, {});
  }

 protected:
  int_type overflow(int_type c) override {
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    const std::lock_guard<std::mutex> lock(mutex_);
    text_.push_back(traits_type::to_char_type(c));
    return c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    text_.append(s, static_cast<size_t>(n));
    return n;
  }

 private:
  std::mutex mutex_;
  std::string text_;
};

// Points std::cout and std::cerr at capture buffers for its lifetime.
class CaptureScope {
 public:
  CaptureScope()
      : previous_out_(std::cout.rdbuf(&out_)),
        previous_err_(std::cerr.rdbuf(&err_)),
        previous_log_(std::clog.rdbuf(&err_)) {}
  ~CaptureScope() {
    std::cout.rdbuf(previous_out_);
    std::cerr.rdbuf(previous_err_);
    std::clog.rdbuf(previous_log_);
  }
  CaptureScope(const CaptureScope&) = delete;
  CaptureScope& operator=(const CaptureScope&) = delete;
  std::string TakeOut() { return out_.Take(); }
  std::string TakeErr() { return err_.Take(); }

 private:
  CaptureBuffer out_, err_;
  std::streambuf* previous_out_;
  std::streambuf* previous_err_;
  std::streambuf* previous_log_;
};

// Progress lines for a Python callable (called with the GIL held, from the reporting thread).
// The first exception it raises is kept (and re-raised after the run); later lines are dropped.
ProgressSink PythonProgressSink(py::object callback, std::shared_ptr<py::object> error) {
  return [callback = std::move(callback), error](const ProgressEvent& e) {
    py::gil_scoped_acquire gil;
    if (*error) return;
    try {
      py::dict d;
      d["label"] = e.label;
      d["done"] = e.done;
      d["total"] = e.total;
      d["fraction"] =
          e.total > 0 ? static_cast<double>(e.done) / static_cast<double>(e.total) : 1.0;
      d["status"] = e.status;
      d["elapsed"] = e.elapsed_seconds;
      d["eta"] = e.eta_seconds;
      d["final"] = e.final_line;
      callback(d);
    } catch (py::error_already_set& failure) {
      *error = failure.value();
    }
  };
}

// Returns {exit_status, stop_signal, stdout text, stderr text}.
py::tuple Run(const std::vector<std::string>& args, py::object progress) {
  int status = 0;
  std::string out, err;
  auto progress_error = std::make_shared<py::object>();
  {
    StopSignalScope signals;
    CaptureScope capture;
    ProgressSink sink;
    if (!progress.is_none()) sink = PythonProgressSink(progress, progress_error);
    const bool with_sink = static_cast<bool>(sink);
    ProgressSink installed;  // taken back after the run, released with the GIL held
    {
      py::gil_scoped_release release;
      if (with_sink) SetProgressSink(std::move(sink));
      try {
        status = cli::RunCommand(args);
      } catch (...) {
        if (with_sink) installed = SetProgressSink({});  // the runs are over
        throw;
      }
      if (with_sink) installed = SetProgressSink({});
      std::cout.flush();
    }
    out = capture.TakeOut();
    err = capture.TakeErr();
  }
  if (*progress_error) {
    py::object e = *progress_error;
    PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(e.ptr())), e.ptr());
    throw py::error_already_set();
  }
  const int stop_signal = experiment::StopRequested() ? experiment::StopExitStatus() - 128 : 0;
  experiment::ClearStopRequest();
  return py::make_tuple(status, stop_signal, out, err);
}

py::dict Report(const std::vector<std::string>& dirs, const std::string& against, bool plots,
                py::handle options) {
  if (dirs.empty()) throw py::value_error("report: no run directory given");
  if (!fs::is_directory(dirs[0]))
    throw py::value_error("report: '" + dirs[0] + "' is not a directory");
  const std::string experiment_file = dirs[0] + "/experiment.yaml";
  if (!fs::exists(experiment_file)) {
    throw py::value_error("report: '" + dirs[0] +
                          "' holds no experiment.yaml; give a run directory made by neuromod.run");
  }
  experiment::ReportRequest request;
  request.against = against;
  request.plots = plots;
  request.options = options.is_none() ? Json::object() : ToJson(options, "options");
  experiment::ReportResult result;
  {
    py::gil_scoped_release release;
    const Json experiment = LoadYamlFile(experiment_file);
    const std::string kind_name = experiment.value("kind", std::string("curriculum"));
    const auto& kind = experiment::ExperimentKindRegistry::Global().Get(kind_name, "kind");
    result = kind.report(dirs, request);
  }
  py::dict out;
  out["markdown"] = result.markdown;
  out["plots"] = py::cast(result.plots);
  return out;
}

// A trained curriculum agent reloaded from DIR/<method>/seed<k>/checkpoint.
class PyAgent {
 public:
  explicit PyAgent(const std::string& run_dir) : run_dir_(run_dir) {
    const std::string config_path = run_dir + "/config.yaml";
    const fs::path experiment_path =
        fs::path(run_dir).parent_path().parent_path() / "experiment.yaml";
    if (!fs::exists(config_path) || !fs::exists(experiment_path)) {
      throw py::value_error("load_agent: '" + run_dir +
                            "' is not a curriculum run directory (DIR/<method>/seed<k> with "
                            "config.yaml, and DIR/experiment.yaml)");
    }
    const Json config = LoadYamlFile(config_path);
    const Json experiment = LoadYamlFile(experiment_path.string());
    Build(config, experiment);
    const auto snapshot = experiment::RunCheckpoint(run_dir).Load();
    if (!snapshot) throw py::value_error("load_agent: '" + run_dir + "' holds no checkpoint");
    for (const char* key : {"method", "seed"}) {  // the checkpoint is this run's
      const Json expected = std::string(key) == "method" ? Json(method_) : config.at("seed");
      if (snapshot->state.contains(key) && snapshot->state[key] != expected) {
        throw py::value_error("load_agent: the checkpoint in '" + run_dir + "' is of " + key + " " +
                              snapshot->state[key].dump() + "; config.yaml says " +
                              expected.dump());
      }
    }
    if (!snapshot->state.value("has_agent", false)) {
      throw py::value_error("load_agent: the checkpoint in '" + run_dir +
                            "' holds no trained agent (the run stopped before its first task "
                            "ended)");
    }
    agent_->Load(snapshot->dir + "/agent");
    completed_tasks_ = snapshot->state.value("next_task", 0);
  }

  // Unpickling: the run's config and experiment trees and the agent saved into `agent_dir`.
  PyAgent(const std::string& run_dir, py::handle config, py::handle experiment,
          const std::string& agent_dir, int completed_tasks)
      : run_dir_(run_dir), completed_tasks_(completed_tasks) {
    Build(ToJson(config, "config"), ToJson(experiment, "experiment"));
    agent_->Load(agent_dir);
  }

  // For pickling: the trees the agent was built from, and its saved files.
  py::object config_tree() const { return FromJson(config_); }
  py::object experiment_tree() const { return FromJson(experiment_); }
  void SaveAgent(const std::string& dir) const { agent_->Save(dir); }

  // `observations`: one observation (the space's shape) or a batch (B, *shape).
  py::object Act(py::handle observations, py::handle task, bool greedy) {
    int batch = 0;
    const py::array obs = Observations(observations, &batch);
    Select(task);
    const auto mode = greedy ? env::ActMode::kGreedy : env::ActMode::kSample;
    const std::span<const std::byte> bytes(static_cast<const std::byte*>(obs.data()),
                                           static_cast<size_t>(obs.nbytes()));
    if (action_space_.is_discrete()) {
      py::array_t<int64_t> actions(batch);
      agent_->Act(bytes, batch, mode, {{actions.mutable_data(), static_cast<size_t>(batch)}, {}});
      if (single_) return py::int_(actions.at(0));
      return actions;
    }
    const auto dim = static_cast<py::ssize_t>(action_space_.numel());
    py::array_t<float> actions({static_cast<py::ssize_t>(batch), dim});
    agent_->Act(bytes, batch, mode,
                {{}, {actions.mutable_data(), static_cast<size_t>(batch * dim)}});
    if (single_) return actions[py::int_(0)];
    return actions;
  }

  py::array_t<float> ActionProbabilities(py::handle observation, py::handle task) {
    int batch = 0;
    const py::array obs = Observations(observation, &batch);
    if (batch != 1 || !single_) {
      throw py::value_error(
          "action_probabilities: give one observation of shape " +
          py::repr(py::tuple(py::cast(observation_space_.shape))).cast<std::string>());
    }
    Select(task);
    const auto probs = agent_->ActionProbabilities(
        {static_cast<const std::byte*>(obs.data()), static_cast<size_t>(obs.nbytes())});
    py::array_t<float> out(static_cast<py::ssize_t>(probs.size()));
    std::copy(probs.begin(), probs.end(), out.mutable_data());
    return out;
  }

  const std::string& method() const { return method_; }
  const std::string& run_dir() const { return run_dir_; }
  int completed_tasks() const { return completed_tasks_; }
  py::list task_names() const {
    py::list out;
    for (const auto& t : tasks_) out.append(t.name);
    return out;
  }
  py::object observation_space() const { return FromJson(observation_space_.ToJson()); }
  py::object action_space() const { return FromJson(action_space_.ToJson()); }
  py::object analysis() const { return FromJson(agent_->Analysis()); }

 private:
  void Build(const Json& config, const Json& experiment) {
    config_ = config;
    experiment_ = experiment;
    if (experiment.value("kind", std::string("curriculum")) != "curriculum") {
      throw py::value_error("load_agent: '" + run_dir_ + "' is a " +
                            experiment.value("kind", std::string()) +
                            " run; load_agent reloads curriculum agents");
    }
    method_ = config.at("method").get<std::string>();
    if (lifelong::IsSingleTaskExpert(method_)) {
      throw py::value_error("load_agent: '" + method_ +
                            "' trains a fresh expert per task and keeps no agent for the whole "
                            "curriculum; load a run of a lifelong method");
    }
    const int label_dim = config.value("label_dim", 0);
    if (!experiment.contains("tasks") || !experiment["tasks"].is_array() ||
        experiment["tasks"].empty()) {
      throw py::value_error("load_agent: " + run_dir_ +
                            ": the experiment's key 'tasks' is not a non-empty list of tasks");
    }
    tasks_ = lifelong::ParseTasks(experiment.at("tasks"), cli::ConfigRoot(), label_dim);
    auto probe = env::MakeEnvironment(tasks_[0].env, tasks_[0].env_config);
    lifelong::AgentContext context;
    context.observation_space = probe->observation_space();
    context.action_space = probe->action_space();
    context.num_tasks = static_cast<int>(tasks_.size());
    context.label_dim = label_dim;
    context.seed = config.at("seed").get<uint64_t>();
    context.threads = 1;
    observation_space_ = context.observation_space;
    action_space_ = context.action_space;
    agent_ = lifelong::MethodRegistry::Global()
                 .Get(method_, "method")
                 .factory(config.at("method_config"), context);
  }

  // `task`: the curriculum index; may be left out (None) only when there is one task.
  void Select(py::handle task) {
    const auto count = static_cast<int>(tasks_.size());
    int index = 0;
    if (task.is_none()) {
      if (count > 1) {
        throw py::value_error("this " + method_ + " agent was trained on " + std::to_string(count) +
                              " tasks; say which one with task= (0.." + std::to_string(count - 1) +
                              ")");
      }
    } else {
      if (PyBool_Check(task.ptr()) || PyFloat_Check(task.ptr()) ||
          !py::hasattr(task, "__index__")) {
        throw py::type_error("task must be an integer index, got " +
                             py::repr(task).cast<std::string>());
      }
      const py::int_ value(py::reinterpret_steal<py::object>(PyNumber_Index(task.ptr())));
      const long long v = PyLong_AsLongLong(value.ptr());
      if (PyErr_Occurred() || v < 0 || v >= count) {
        PyErr_Clear();
        throw py::value_error("task " + py::repr(task).cast<std::string>() +
                              " is outside the curriculum's " + std::to_string(count) +
                              " tasks (0.." + std::to_string(count - 1) + ")");
      }
      index = static_cast<int>(v);
    }
    agent_->SelectTask(lifelong::TaskId{index, tasks_[static_cast<size_t>(index)].label});
  }

  py::array Observations(py::handle observations, int* batch) {
    const py::dtype dtype = NumpyDtype(observation_space_.dtype);
    py::array a = py::array::ensure(observations);
    if (!a) {
      PyErr_Clear();
      throw py::type_error("observations must be a numpy array (or nested lists) of " +
                           py::str(py::handle(dtype)).cast<std::string>());
    }
    if (!a.dtype().equal(dtype)) {
      const auto np = py::module_::import("numpy");
      if (!np.attr("can_cast")(a.dtype(), dtype, "same_kind").cast<bool>()) {
        throw py::type_error("observations of dtype " +
                             py::str(py::handle(a.dtype())).cast<std::string>() +
                             " cannot be read as the observation space's " +
                             py::str(py::handle(dtype)).cast<std::string>());
      }
    }
    a = a.attr("astype")(dtype, py::arg("order") = "C", py::arg("copy") = false);
    const auto& shape = observation_space_.shape;
    const auto ndim = static_cast<py::ssize_t>(shape.size());
    auto matches = [&](py::ssize_t offset) {
      if (a.ndim() != ndim + offset) return false;
      for (py::ssize_t d = 0; d < ndim; ++d) {
        if (a.shape(d + offset) != shape[static_cast<size_t>(d)]) return false;
      }
      return true;
    };
    if (matches(0)) {
      single_ = true;
      *batch = 1;
    } else if (matches(1) && a.shape(0) > 0) {
      single_ = false;
      *batch = static_cast<int>(a.shape(0));
    } else {
      throw py::value_error(
          "observations of shape " + py::repr(a.attr("shape")).cast<std::string>() +
          " are neither one observation of shape " +
          py::repr(py::tuple(py::cast(shape))).cast<std::string>() + " nor a batch (B, *shape)");
    }
    return a;
  }

  std::string run_dir_;
  Json config_, experiment_;
  std::string method_;
  std::vector<lifelong::TaskSpec> tasks_;
  env::Space observation_space_;
  env::Space action_space_;
  std::unique_ptr<lifelong::Agent> agent_;
  int completed_tasks_ = 0;
  bool single_ = true;
};

}  // namespace

void BindRuns(py::module_& m) {
  m.def("_run", &Run, py::arg("args"), py::arg("progress") = py::none(),
        "Runs `neuromod run <args>` printing nothing; returns (exit status, stop signal or 0, "
        "what it would print on stdout, on stderr); progress lines go to `progress(dict)`.");
  m.def("_report", &Report, py::arg("dirs"), py::arg("against") = "", py::arg("plots") = true,
        py::arg("options") = py::none());
  m.def("_experiment_names", [] { return experiment::ExperimentRegistry::Global().Names(); });
  m.def("_method_names", [] { return lifelong::MethodRegistry::Global().Names(); });
  py::class_<PyAgent>(m, "_Agent", py::dynamic_attr())
      .def(py::init<const std::string&>(), py::arg("run_dir"))
      .def(py::init<const std::string&, py::handle, py::handle, const std::string&, int>(),
           py::arg("run_dir"), py::arg("config"), py::arg("experiment"), py::arg("agent_dir"),
           py::arg("completed_tasks"))
      .def("act", Checked(&PyAgent::Act), py::arg("obs"), py::kw_only(),
           py::arg("task") = py::none(), py::arg("greedy") = true)
      .def("action_probabilities", Checked(&PyAgent::ActionProbabilities), py::arg("obs"),
           py::kw_only(), py::arg("task") = py::none())
      .def("_save_agent", Checked(&PyAgent::SaveAgent), py::arg("dir"))
      .def_property_readonly("_config", Checked(&PyAgent::config_tree))
      .def_property_readonly("_experiment", Checked(&PyAgent::experiment_tree))
      .def("analysis", Checked(&PyAgent::analysis))
      .def_property_readonly("method", Checked(&PyAgent::method))
      .def_property_readonly("run_dir", Checked(&PyAgent::run_dir))
      .def_property_readonly("completed_tasks", Checked(&PyAgent::completed_tasks))
      .def_property_readonly("task_names", Checked(&PyAgent::task_names))
      .def_property_readonly("_observation_space", Checked(&PyAgent::observation_space))
      .def_property_readonly("_action_space", Checked(&PyAgent::action_space));
}

}  // namespace neuromod::python
