#include "neuromod/experiment/run_summary.h"

#include "neuromod/core/error.h"

namespace neuromod::experiment {
namespace {

const Json& Field(const Json& j, const char* key, const std::string& file) {
  if (!j.is_object() || !j.contains(key)) {
    throw RuntimeFailure("summary " + file + ": key '" + key + "' is missing");
  }
  return j[key];
}

}  // namespace

void RunSummary::WriteTo(Json& out) const {
  out["experiment"] = experiment;
  out["method"] = method;
  out["seed"] = seed;
  out["wall_seconds"] = wall_seconds;
  out["env_steps"] = env_steps;
  out["method_info"] = {{"single_task_expert", single_task_expert},
                        {"reports_forward_transfer", reports_forward_transfer}};
  out["timing"] = {{"seconds_env", timing.seconds_env},
                   {"seconds_inference", timing.seconds_inference},
                   {"seconds_update", timing.seconds_update},
                   {"seconds_evaluation", timing.seconds_evaluation},
                   {"seconds_task_end", timing.seconds_task_end},
                   {"seconds_checkpoint", timing.seconds_checkpoint},
                   {"env_steps_per_second", timing.env_steps_per_second}};
}

RunSummary RunSummary::ReadFrom(const Json& j, const std::string& file) {
  RunSummary s;
  try {
    s.experiment = Field(j, "experiment", file).get<std::string>();
    s.method = Field(j, "method", file).get<std::string>();
    s.seed = Field(j, "seed", file).get<uint64_t>();
    s.wall_seconds = Field(j, "wall_seconds", file).get<double>();
    s.env_steps = Field(j, "env_steps", file).get<int64_t>();
    if (j.contains("method_info")) {
      const Json& info = j["method_info"];
      s.single_task_expert = info.value("single_task_expert", false);
      s.reports_forward_transfer = info.value("reports_forward_transfer", true);
    }
    if (j.contains("timing") && j["timing"].is_object()) {
      const Json& t = j["timing"];
      s.timing.seconds_env = t.value("seconds_env", 0.0);
      s.timing.seconds_inference = t.value("seconds_inference", 0.0);
      s.timing.seconds_update = t.value("seconds_update", 0.0);
      s.timing.seconds_evaluation = t.value("seconds_evaluation", 0.0);
      s.timing.seconds_task_end = t.value("seconds_task_end", 0.0);
      s.timing.seconds_checkpoint = t.value("seconds_checkpoint", 0.0);
      s.timing.env_steps_per_second = t.value("env_steps_per_second", 0.0);
    }
  } catch (const Json::exception& e) {
    throw RuntimeFailure("summary " + file + " has a field of the wrong type: " + e.what());
  }
  return s;
}

}  // namespace neuromod::experiment
