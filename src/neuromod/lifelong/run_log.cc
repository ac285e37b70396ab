#include "neuromod/lifelong/run_log.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "neuromod/core/error.h"
#include "neuromod/core/files.h"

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

// Splits one CSV line into cells, honouring RFC 4180 quotes ("a,b" and "" inside quotes).
std::vector<std::string> SplitCsvLine(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);  // CRLF files
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cells.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cells.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

std::string CsvCell(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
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
  for (const auto& n : task_names) out << "," << CsvCell(n);
  out << "\n";
  for (const auto& r : rows) {
    out << r.iteration << "," << r.env_steps << "," << r.task;
    for (double v : r.returns) out << "," << Number(v);
    out << "\n";
  }
  return out.str();
}

std::string TrainCsv(const std::vector<TrainRow>& rows,
                     const std::vector<std::string>& statistic_names) {
  std::ostringstream out;
  out << "task,iteration,env_steps,mean_return,episodes";
  for (const auto& n : statistic_names) out << "," << CsvCell(n);
  out << "\n";
  for (const auto& r : rows) {
    NEUROMOD_CHECK(r.values.size() == statistic_names.size(), "train row with ", r.values.size(),
                   " statistics for ", statistic_names.size(), " columns");
    out << r.task << "," << r.iteration << "," << r.env_steps << "," << Number(r.mean_return) << ","
        << r.episodes;
    for (double v : r.values) out << "," << Number(v);
    out << "\n";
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

std::vector<TrainRow> ReadTrainCsv(const std::string& path,
                                   std::vector<std::string>* statistic_names) {
  std::string header;
  const auto rows = ReadCsv(path, &header);
  const auto columns = SplitCsvLine(header);
  constexpr size_t kFixed = 5;
  if (columns.size() < kFixed || columns[0] != "task" || columns[3] != "mean_return") {
    throw RuntimeFailure("unexpected header in " + path);
  }
  if (statistic_names) statistic_names->assign(columns.begin() + kFixed, columns.end());
  std::vector<TrainRow> out;
  for (const auto& c : rows) {
    if (c.size() != columns.size()) throw RuntimeFailure("ragged row in " + path);
    TrainRow r;
    r.task = static_cast<int>(ParseNumber(c[0], path));
    r.iteration = static_cast<int64_t>(ParseNumber(c[1], path));
    r.env_steps = static_cast<int64_t>(ParseNumber(c[2], path));
    r.mean_return = ParseNumber(c[3], path);
    r.episodes = static_cast<int>(ParseNumber(c[4], path));
    for (size_t i = kFixed; i < c.size(); ++i) r.values.push_back(ParseNumber(c[i], path));
    out.push_back(std::move(r));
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
  Json out = Json::array({r.task, r.iteration, r.env_steps, NanToNull(r.mean_return), r.episodes});
  for (double v : r.values) out.push_back(NanToNull(v));
  return out;
}

TrainRow TrainRowFromJson(const Json& j) {
  TrainRow r;
  r.task = j.at(0).get<int>();
  r.iteration = j.at(1).get<int64_t>();
  r.env_steps = j.at(2).get<int64_t>();
  r.mean_return = NullToNan(j.at(3));
  r.episodes = j.at(4).get<int>();
  for (size_t i = 5; i < j.size(); ++i) r.values.push_back(NullToNan(j.at(i)));
  return r;
}

}  // namespace neuromod::lifelong
