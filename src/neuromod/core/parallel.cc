#include "neuromod/core/parallel.h"

#include <algorithm>

#include "neuromod/core/error.h"

namespace neuromod {
namespace {
thread_local const ThreadPool* current_pool = nullptr;
}  // namespace

ThreadPool::ThreadPool(int threads) {
  NEUROMOD_CHECK(threads >= 1, "ThreadPool needs at least one thread, got ", threads);
  workers_.reserve(static_cast<size_t>(threads));
  for (int w = 0; w < threads; ++w) workers_.emplace_back([this, w] { WorkerLoop(w); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  work_ready_.notify_all();
  for (auto& t : workers_) t.join();
}

int ThreadPool::HardwareThreads() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

bool ThreadPool::OnWorkerThread() const { return current_pool == this; }

void ThreadPool::ParallelFor(int64_t n, const Task& fn, const ForOptions& options) {
  if (n <= 0) return;
  if (OnWorkerThread()) {  // nested: run inline, in order
    for (int64_t i = 0; i < n; ++i) fn(i, 0);
    return;
  }
  std::lock_guard<std::mutex> job_lock(job_mutex_);
  std::unique_lock<std::mutex> lock(mutex_);
  task_ = &fn;
  count_ = n;
  next_ = 0;
  running_ = 0;
  failed_index_ = -1;
  failure_ = nullptr;
  work_ready_.notify_all();
  auto finished = [this] { return next_ >= count_ && running_ == 0; };
  while (!finished()) {
    if (options.on_tick) {
      if (!work_done_.wait_for(lock, options.tick, finished)) {
        lock.unlock();
        options.on_tick();
        lock.lock();
      }
    } else {
      work_done_.wait(lock, finished);
    }
  }
  task_ = nullptr;
  std::exception_ptr failure = failure_;
  failure_ = nullptr;
  lock.unlock();
  if (failure) std::rethrow_exception(failure);
}

void ThreadPool::WorkerLoop(int worker) {
  current_pool = this;
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    work_ready_.wait(lock, [&] { return stop_ || (task_ != nullptr && next_ < count_); });
    if (stop_) return;
    const int64_t index = next_++;
    ++running_;
    const Task* task = task_;
    lock.unlock();
    std::exception_ptr error;
    try {
      (*task)(index, worker);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    --running_;
    if (error && (failed_index_ < 0 || index < failed_index_)) {
      failed_index_ = index;
      failure_ = error;
    }
    if (error) next_ = count_;  // skip what has not started
    if (next_ >= count_ && running_ == 0) work_done_.notify_all();
  }
}

}  // namespace neuromod
