#include "neuromod/lifelong/run_log.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "neuromod/core/error.h"
#include "neuromod/core/files.h"
#include "neuromod/core/strings.h"

namespace neuromod::lifelong {
namespace {

std::string Number(double v) {
  if (std::isnan(v)) return "";
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

double ParseNumber(const std::string& cell, const std::string& path) {
  if (cell.empty()) return std::numeric_limits<double>::quiet_NaN();
  try {
    size_t used = 0;
    const double v = std::stod(cell, &used);
    if (used == cell.size()) return v;
  } catch (const std::exception&) {
  }
  throw RuntimeFailure("malformed number '" + cell + "' in " + path);
}

std::vector<std::string> SplitCsvLine(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);  // CRLF files
  return Split(line, ',');
}

std::vector<std::vector<std::string>> ReadCsv(const std::string& path, std::string* header) {
  std::istringstream in(ReadFile(path));
  std::string line;
  std::vector<std::vector<std::string>> rows;
  if (!std::getline(in, line)) throw RuntimeFailure("empty CSV file " + path);
  *header = line;
  while (std::getline(in, line)) {
    if (!line.empty()) rows.push_back(SplitCsvLine(line));
  }
  return rows;
}

}  // namespace

std::string EvalCsv(const std::vector<EvalRow>& rows, const std::vector<std::string>& task_names) {
  std::ostringstream out;
  out << "iteration,env_steps,task";
  for (const auto& n : task_names) out << "," << n;
  out << "\n";
  for (const auto& r : rows) {
    out << r.iteration << "," << r.env_steps << "," << r.task;
    for (double v : r.returns) out << "," << Number(v);
    out << "\n";
  }
  return out.str();
}

std::string TrainCsv(const std::vector<TrainRow>& rows) {
  std::ostringstream out;
  out << "task,iteration,env_steps,mean_return,episodes,policy_loss,value_loss,entropy,penalty,"
         "grad_norm\n";
  for (const auto& r : rows) {
    out << r.task << "," << r.iteration << "," << r.env_steps << "," << Number(r.mean_return) << ","
        << r.episodes << "," << Number(r.policy_loss) << "," << Number(r.value_loss) << ","
        << Number(r.entropy) << "," << Number(r.penalty) << "," << Number(r.grad_norm) << "\n";
  }
  return out.str();
}

std::vector<EvalRow> ReadEvalCsv(const std::string& path, std::vector<std::string>* task_names) {
  std::string header;
  const auto rows = ReadCsv(path, &header);
  const auto columns = SplitCsvLine(header);
  if (columns.size() < 4 || columns[0] != "iteration") {
    throw RuntimeFailure("unexpected header in " + path);
  }
  if (task_names) task_names->assign(columns.begin() + 3, columns.end());
  std::vector<EvalRow> out;
  for (const auto& cells : rows) {
    if (cells.size() != columns.size()) throw RuntimeFailure("ragged row in " + path);
    EvalRow r;
    r.iteration = static_cast<int64_t>(ParseNumber(cells[0], path));
    r.env_steps = static_cast<int64_t>(ParseNumber(cells[1], path));
    r.task = static_cast<int>(ParseNumber(cells[2], path));
    for (size_t i = 3; i < cells.size(); ++i) r.returns.push_back(ParseNumber(cells[i], path));
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<TrainRow> ReadTrainCsv(const std::string& path) {
  std::string header;
  const auto rows = ReadCsv(path, &header);
  std::vector<TrainRow> out;
  for (const auto& c : rows) {
    if (c.size() != 10) throw RuntimeFailure("ragged row in " + path);
    TrainRow r;
    r.task = static_cast<int>(ParseNumber(c[0], path));
    r.iteration = static_cast<int64_t>(ParseNumber(c[1], path));
    r.env_steps = static_cast<int64_t>(ParseNumber(c[2], path));
    r.mean_return = ParseNumber(c[3], path);
    r.episodes = static_cast<int>(ParseNumber(c[4], path));
    r.policy_loss = ParseNumber(c[5], path);
    r.value_loss = ParseNumber(c[6], path);
    r.entropy = ParseNumber(c[7], path);
    r.penalty = ParseNumber(c[8], path);
    r.grad_norm = ParseNumber(c[9], path);
    out.push_back(r);
  }
  return out;
}

namespace {
Json NanToNull(double v) { return std::isnan(v) ? Json(nullptr) : Json(v); }
double NullToNan(const Json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}
}  // namespace

Json ToJson(const EvalRow& row) {
  Json returns = Json::array();
  for (double v : row.returns) returns.push_back(NanToNull(v));
  return {{"iteration", row.iteration},
          {"env_steps", row.env_steps},
          {"task", row.task},
          {"returns", returns}};
}

EvalRow EvalRowFromJson(const Json& j) {
  EvalRow r;
  r.iteration = j.at("iteration").get<int64_t>();
  r.env_steps = j.at("env_steps").get<int64_t>();
  r.task = j.at("task").get<int>();
  for (const auto& v : j.at("returns")) r.returns.push_back(NullToNan(v));
  return r;
}

Json ToJson(const TrainRow& r) {
  return Json::array({r.task, r.iteration, r.env_steps, NanToNull(r.mean_return), r.episodes,
                      NanToNull(r.policy_loss), NanToNull(r.value_loss), NanToNull(r.entropy),
                      NanToNull(r.penalty), NanToNull(r.grad_norm)});
}

TrainRow TrainRowFromJson(const Json& j) {
  TrainRow r;
  r.task = j.at(0).get<int>();
  r.iteration = j.at(1).get<int64_t>();
  r.env_steps = j.at(2).get<int64_t>();
  r.mean_return = NullToNan(j.at(3));
  r.episodes = j.at(4).get<int>();
  r.policy_loss = NullToNan(j.at(5));
  r.value_loss = NullToNan(j.at(6));
  r.entropy = NullToNan(j.at(7));
  r.penalty = NullToNan(j.at(8));
  r.grad_norm = NullToNan(j.at(9));
  return r;
}

}  // namespace neuromod::lifelong
