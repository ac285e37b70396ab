#include "neuromod/experiment/run_jobs.h"

#include <algorithm>
#include <exception>

#include "neuromod/core/json_file.h"
#include "neuromod/core/parallel.h"
#include "neuromod/core/progress.h"
#include "neuromod/experiment/interrupt.h"

namespace neuromod::experiment {

std::string RunDirectoryOf(const std::string& out_dir, const std::string& method, uint64_t seed) {
  return out_dir + "/" + method + "/seed" + std::to_string(seed);
}

std::vector<RunJob> PlanRunJobs(const std::string& out_dir, const std::vector<std::string>& methods,
                                const std::vector<uint64_t>& seeds) {
  std::vector<RunJob> jobs;
  jobs.reserve(methods.size() * seeds.size());
  for (const auto& method : methods) {
    for (const uint64_t seed : seeds)
      jobs.push_back({method, seed, RunDirectoryOf(out_dir, method, seed)});
  }
  return jobs;
}

RunOutcomeLine RunOneJob(const RunJob& job, const JobFunction& run) {
  RunOutcomeLine line;
  line.method = job.method;
  line.seed = job.seed;
  if (StopRequested()) {  // never started: a --resume runs it from scratch
    line.status = RunStatus::kInterrupted;
    line.message = "not started before the stop";
    return line;
  }
  try {
    JobResult result = run(job);
    line.status = result.status;
    line.message = std::move(result.message);
  } catch (const std::exception& e) {
    line.status = RunStatus::kFailed;
    line.message = OneLine(e);  // one line naming the problem, not a library's trace
  }
  return line;
}

RunResults RunJobsSideBySide(const std::vector<RunJob>& jobs, int threads,
                             const JobProgress& progress, const JobFunction& run) {
  RunResults results;
  results.runs.resize(jobs.size());
  if (jobs.empty()) return results;
  std::atomic<size_t> started{0};
  ThreadPool pool(std::clamp<int>(threads, 1, static_cast<int>(jobs.size())));
  Progress line(progress.label, progress.total, progress.quiet);
  const std::string of_jobs = "/" + std::to_string(jobs.size()) + " runs started";
  ThreadPool::ForOptions for_options;
  for_options.on_tick = [&] {
    line.Update(progress.done != nullptr ? progress.done->load() : 0,
                std::to_string(std::min(started.load(), jobs.size())) + of_jobs);
  };
  pool.ParallelFor(
      static_cast<int64_t>(jobs.size()),
      [&](int64_t i, int) {
        const RunJob& job = jobs[static_cast<size_t>(i)];
        results.runs[static_cast<size_t>(i)] = RunOneJob(job, [&](const RunJob& j) {
          ++started;
          return run(j);
        });
      },
      for_options);
  line.Finish(std::to_string(jobs.size()) + " runs");
  return results;
}

}  // namespace neuromod::experiment
