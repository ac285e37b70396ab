// A fixed pool of worker threads for the work the systems run side by side: curriculum runs
// (method × seed), meta-RL tasks of a meta-batch, individuals of an evolutionary population.
//
// `ParallelFor(n, fn)` calls fn(i, worker) once for every i in [0, n) and returns when all have
// finished. Items are handed out in index order to whichever worker is free, so callers that
// write results by index get the same results whatever the thread count or scheduling (the
// determinism rule: same seed + thread count → same bits, and most callers do not even depend on
// the count). The calling thread waits — optionally calling `on_tick` every `tick` for progress
// output — and rethrows the exception of the lowest failed index once every started item ended;
// items not started after a failure are skipped. A ParallelFor issued from inside a worker of the
// same pool runs inline on that worker.
#ifndef NEUROMOD_CORE_PARALLEL_H_
#define NEUROMOD_CORE_PARALLEL_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace neuromod {

class ThreadPool {
 public:
  using Task = std::function<void(int64_t index, int worker)>;

  struct ForOptions {
    std::function<void()> on_tick;  // called on the waiting thread every `tick` (may be empty)
    std::chrono::milliseconds tick{200};
  };

  // `threads` >= 1 workers.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()); }

  void ParallelFor(int64_t n, const Task& fn) { ParallelFor(n, fn, ForOptions{}); }
  void ParallelFor(int64_t n, const Task& fn, const ForOptions& options);

  // Cores this process may use (at least 1).
  static int HardwareThreads();

 private:
  void WorkerLoop(int worker);
  bool OnWorkerThread() const;

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable work_done_;
  // The job in flight (one at a time; ParallelFor calls from different threads queue up).
  std::mutex job_mutex_;
  const Task* task_ = nullptr;
  int64_t count_ = 0;
  int64_t next_ = 0;
  int64_t running_ = 0;
  int64_t failed_index_ = -1;
  std::exception_ptr failure_;
  bool stop_ = false;
};

}  // namespace neuromod

#endif  // NEUROMOD_CORE_PARALLEL_H_
