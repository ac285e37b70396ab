// What a meta-RL run writes (docs/cli.md's run directory): `train.csv` (one row per iteration:
// pre/post-update return, inner and surrogate losses, KL, accepted line-search step, timings),
// `meta_test.csv` (one row per meta-test and update step), `summary.json` (the final meta-test as
// the contract's `meta_test` list, parameter count, best iteration, ...), `analysis.json` (the CKA
// matrices) and the checkpoint's parameter payloads (θ and the best θ as raw float32). Also the
// readers `neuromod report` uses.
#ifndef NEUROMOD_SYSTEMS_METARL_RUN_FILES_H_
#define NEUROMOD_SYSTEMS_METARL_RUN_FILES_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "neuromod/systems/metarl/metarl_run.h"

namespace neuromod::metarl {

std::string TrainCsvHeader();
std::string TrainCsvRow(const IterationStats& stats, double seconds);

// `checkpoint`: "training" (during training), "final" or "best" (after it).
std::string MetaTestCsvHeader();
std::string MetaTestCsvRows(int64_t iteration, const std::string& checkpoint,
                            const MetaTestResult& result);

// The contract's meta_test list: [{"update": k, "mean_return": x, "success_rate": y}, ...].
nlohmann::json MetaTestJson(const MetaTestResult& result);

// Policy parameters as a raw float32 file (a checkpoint payload). ReadParameters throws
// RuntimeFailure naming the file if it does not hold exactly `expected` floats.
void WriteParameters(const std::string& path, std::span<const float> theta);
std::vector<float> ReadParameters(const std::string& path, int64_t expected);

// One meta-test row read back from meta_test.csv.
struct MetaTestRow {
  int64_t iteration = 0;
  std::string checkpoint;
  int64_t update = 0;
  double mean_return = 0.0, success_rate = 0.0;
};
std::vector<MetaTestRow> ReadMetaTestCsv(const std::string& path);

}  // namespace neuromod::metarl

#endif  // NEUROMOD_SYSTEMS_METARL_RUN_FILES_H_
