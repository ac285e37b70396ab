// The (method, seed) runs of one `neuromod run` request and how they are executed: every kind
// (curriculum, metarl, pearl, penna) plans the same jobs — methods × seeds, each into
// <out>/<method>/seed<k> — and ends each the same way: a job not started before a stop is
// "interrupted" (a --resume runs it), an exception makes it "failed" with its message, and the
// results come back in job order whatever the thread count (the determinism rule). Kinds whose
// runs are independent run them side by side on `--threads` workers with one progress line.
#ifndef NEUROMOD_EXPERIMENT_RUN_JOBS_H_
#define NEUROMOD_EXPERIMENT_RUN_JOBS_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "neuromod/experiment/experiment.h"

namespace neuromod::experiment {

struct RunJob {
  std::string method;
  uint64_t seed = 0;
  std::string dir;  // <out>/<method>/seed<k>
};

// The run directory of one (method, seed) inside a request's output directory.
std::string RunDirectoryOf(const std::string& out_dir, const std::string& method, uint64_t seed);

// Method-major: every seed of methods[0], then of methods[1], ...
std::vector<RunJob> PlanRunJobs(const std::string& out_dir, const std::vector<std::string>& methods,
                                const std::vector<uint64_t>& seeds);

// How one job's run ended, as the kind's run function reports it.
struct JobResult {
  RunStatus status = RunStatus::kCompleted;
  std::string message;  // what failed and what was kept (empty when completed)
};
using JobFunction = std::function<JobResult(const RunJob&)>;

// Runs one job unless a stop was already requested; maps an exception to kFailed.
RunOutcomeLine RunOneJob(const RunJob& job, const JobFunction& run);

// Progress of a whole request: `total` units (steps, iterations) of which `*done` are finished;
// the kind's runs advance `*done`.
struct JobProgress {
  std::string label;
  int64_t total = 0;
  const std::atomic<int64_t>* done = nullptr;
  bool quiet = false;
};

// Runs the jobs on min(threads, jobs) workers, handed out in job order; the status line counts
// the runs started.
RunResults RunJobsSideBySide(const std::vector<RunJob>& jobs, int threads,
                             const JobProgress& progress, const JobFunction& run);

}  // namespace neuromod::experiment

#endif  // NEUROMOD_EXPERIMENT_RUN_JOBS_H_
