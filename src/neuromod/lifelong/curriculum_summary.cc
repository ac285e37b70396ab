#include "neuromod/lifelong/curriculum_summary.h"

#include <cmath>

#include "neuromod/core/error.h"
#include "neuromod/core/files.h"

namespace neuromod::lifelong {
namespace {

Json OptionalJson(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

std::optional<double> ReadOptional(const Json& v, const std::string& what) {
  if (v.is_null()) return std::nullopt;
  if (!v.is_number()) throw RuntimeFailure(what + " is not a number or null");
  return v.get<double>();
}

std::vector<std::optional<double>> ReadOptionalList(const Json& v, const std::string& what) {
  if (!v.is_array()) throw RuntimeFailure(what + " is not a list");
  std::vector<std::optional<double>> out;
  for (const auto& x : v) out.push_back(ReadOptional(x, what));
  return out;
}

ForwardTransferSummary ReadForwardTransfer(const Json& v, const std::string& what) {
  if (!v.is_object() || !v.contains("mean") || !v.contains("per_task")) {
    throw RuntimeFailure(what + " is not {mean, per_task}");
  }
  return {ReadOptional(v["mean"], what + ".mean"),
          ReadOptionalList(v["per_task"], what + ".per_task")};
}

}  // namespace

std::optional<double> OptionalValue(double v) {
  return std::isnan(v) ? std::nullopt : std::optional<double>(v);
}

Json ToJson(const ForwardTransferSummary& ft) {
  Json per_task = Json::array();
  for (const auto& v : ft.per_task) per_task.push_back(OptionalJson(v));
  return {{"mean", OptionalJson(ft.mean)}, {"per_task", per_task}};
}

Json CurriculumSummary::ToJson() const {
  Json out = Json::object();
  run.WriteTo(out);
  out["total_eval"] = total_eval;
  out["forward_transfer"] = lifelong::ToJson(forward_transfer);
  if (forward_transfer_evaluation) {
    out["forward_transfer_evaluation"] = lifelong::ToJson(*forward_transfer_evaluation);
  }
  Json final_json = Json::array();
  for (const auto& v : final_eval) final_json.push_back(OptionalJson(v));
  out["final_eval"] = final_json;
  out["task_names"] = task_names;
  return out;
}

CurriculumSummary CurriculumSummary::FromJson(const Json& j, const std::string& file) {
  CurriculumSummary s;
  s.run = experiment::RunSummary::ReadFrom(j, file);
  const std::string where = "summary " + file + ": key ";
  if (!j.contains("total_eval") || !j["total_eval"].is_number()) {
    throw RuntimeFailure(where + "'total_eval' is missing or not a number");
  }
  s.total_eval = j["total_eval"].get<double>();
  if (j.contains("forward_transfer")) {
    s.forward_transfer = ReadForwardTransfer(j["forward_transfer"], where + "'forward_transfer'");
  }
  if (j.contains("forward_transfer_evaluation")) {
    s.forward_transfer_evaluation = ReadForwardTransfer(j["forward_transfer_evaluation"],
                                                        where + "'forward_transfer_evaluation'");
  }
  if (!j.contains("final_eval")) throw RuntimeFailure(where + "'final_eval' is missing");
  s.final_eval = ReadOptionalList(j["final_eval"], where + "'final_eval'");
  if (j.contains("task_names")) {
    for (const auto& n : j["task_names"]) {
      if (!n.is_string()) throw RuntimeFailure(where + "'task_names' holds a non-string");
      s.task_names.push_back(n.get<std::string>());
    }
  }
  return s;
}

CurriculumSummary CurriculumSummary::Read(const std::string& path) {
  Json j;
  try {
    j = Json::parse(ReadFile(path));
  } catch (const Json::exception&) {
    throw RuntimeFailure("summary " + path + " is not valid JSON");
  }
  return FromJson(j, path);
}

void CurriculumSummary::Write(const std::string& path) const {
  WriteFileAtomic(path, ToJson().dump(2) + "\n");
}

}  // namespace neuromod::lifelong
