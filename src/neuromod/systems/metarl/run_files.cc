#include "neuromod/systems/metarl/run_files.h"

#include <cmath>
#include <cstring>
#include <iomanip>
#include <sstream>

#include "neuromod/core/error.h"
#include "neuromod/core/files.h"

namespace neuromod::metarl {
namespace {

std::string Number(double v) {
  std::ostringstream s;
  s << std::setprecision(9) << v;
  return s.str();
}

std::string FloatsToBytes(std::span<const float> v) {
  std::string bytes(v.size() * sizeof(float), '\0');
  if (!v.empty()) std::memcpy(bytes.data(), v.data(), bytes.size());
  return bytes;
}

std::vector<float> BytesToFloats(const std::string& bytes, int64_t expected,
                                 const std::string& path) {
  if (static_cast<int64_t>(bytes.size()) != expected * static_cast<int64_t>(sizeof(float))) {
    throw RuntimeFailure(internal::Concat("checkpoint file ", path, " has ", bytes.size(),
                                          " bytes; the policy needs ", expected, " floats"));
  }
  std::vector<float> v(static_cast<size_t>(expected));
  std::memcpy(v.data(), bytes.data(), bytes.size());
  // Only finite parameters are ever checkpointed (the run stops first), so anything else is
  // corruption the checksum did not catch (e.g. a file rewritten together with its manifest).
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw RuntimeFailure(internal::Concat("checkpoint file ", path, " holds a non-finite ",
                                            "parameter (index ", i, ")"));
    }
  }
  return v;
}

}  // namespace

std::string TrainCsvHeader() {
  return "iteration,pre_return,post_return,inner_loss,surrogate_before,surrogate_after,kl,"
         "step_size,line_search_tries,accepted,env_steps,pre_rows,pre_steps,post_rows,post_steps,"
         "sampling_s,baseline_s,inner_s,gradient_s,hvp_cg_s,line_search_s,iteration_s\n";
}

std::string TrainCsvRow(const IterationStats& s, double seconds) {
  std::ostringstream row;
  row << s.iteration << ',' << Number(s.pre_return) << ',' << Number(s.post_return) << ','
      << Number(s.inner_loss) << ',' << Number(s.trpo.old_loss) << ',' << Number(s.trpo.new_loss)
      << ',' << Number(s.trpo.kl) << ',' << Number(s.trpo.step_size) << ','
      << s.trpo.line_search_tries << ',' << (s.trpo.accepted ? 1 : 0) << ',' << s.env_steps << ','
      << s.pre_rows << ',' << s.pre_steps << ',' << s.post_rows << ',' << s.post_steps << ','
      << Number(s.sampling_seconds) << ',' << Number(s.baseline_seconds) << ','
      << Number(s.inner_seconds) << ',' << Number(s.trpo.gradient_seconds) << ','
      << Number(s.trpo.cg_seconds) << ',' << Number(s.trpo.line_search_seconds) << ','
      << Number(seconds) << '\n';
  return row.str();
}

std::string MetaTestCsvHeader() {
  return "iteration,checkpoint,update,mean_return,success_rate,reference_ci\n";
}

std::string MetaTestCsvRows(int64_t iteration, const std::string& checkpoint,
                            const MetaTestResult& r) {
  std::ostringstream rows;
  for (size_t k = 0; k < r.mean_return.size(); ++k) {
    rows << iteration << ',' << checkpoint << ',' << k << ',' << Number(r.mean_return[k]) << ','
         << Number(r.success_rate[k]) << ',' << Number(r.reference_ci[k]) << '\n';
  }
  return rows.str();
}

nlohmann::json MetaTestJson(const MetaTestResult& r) {
  nlohmann::json list = nlohmann::json::array();
  for (size_t k = 0; k < r.mean_return.size(); ++k) {
    list.push_back(
        {{"update", k}, {"mean_return", r.mean_return[k]}, {"success_rate", r.success_rate[k]}});
  }
  return list;
}

void WriteParameters(const std::string& path, std::span<const float> theta) {
  WriteFileAtomic(path, FloatsToBytes(theta));
}

std::vector<float> ReadParameters(const std::string& path, int64_t expected) {
  return BytesToFloats(ReadFile(path), expected, path);
}

std::vector<MetaTestRow> ReadMetaTestCsv(const std::string& path) {
  std::istringstream in(ReadFile(path));
  std::string line;
  std::getline(in, line);  // header
  std::vector<MetaTestRow> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream fields(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(fields, cell, ',')) cells.push_back(cell);
    if (cells.size() < 5) {
      throw RuntimeFailure(internal::Concat(path, ": malformed row '", line, "'"));
    }
    try {
      rows.push_back({std::stoll(cells[0]), cells[1], std::stoll(cells[2]), std::stod(cells[3]),
                      std::stod(cells[4])});
    } catch (const std::exception&) {
      throw RuntimeFailure(internal::Concat(path, ": malformed row '", line, "'"));
    }
  }
  return rows;
}

}  // namespace neuromod::metarl
