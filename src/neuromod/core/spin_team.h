// A small team of threads that run one short function together, for work split finer than
// ThreadPool's items (core/parallel.h): the passes of one PPO minibatch (thesis §5.4, Table 5.14:
// minibatches of 8, about 0.2 ms each), where a condition-variable wake-up per pass would cost as
// much as the pass. The caller is member 0; the helpers spin on a generation counter between
// calls and sleep (futex wait) only after they have been idle for a while, so a run that
// alternates short parallel passes with serial work keeps them awake.
//
// `Run(fn)` calls fn(part, size) once for every part in [0, size) and returns when all have
// returned. Parts are claimed by whichever member is free (the caller included), so a helper that
// the scheduler has paused does not hold the caller up; callers that give each part a fixed range
// (Partition) and reduce in a fixed order get results that do not depend on the team's size or on
// who ran which part. fn must not throw: an exception in a helper terminates the process (it is
// meant for arithmetic kernels whose checks happen before).
#ifndef NEUROMOD_CORE_SPIN_TEAM_H_
#define NEUROMOD_CORE_SPIN_TEAM_H_

#include <atomic>
#include <cstdint>
#include <thread>
#include <utility>
#include <vector>

namespace neuromod {

// Part `member` of `parts` of [0, n), as [begin, end): contiguous, in order, boundaries at
// multiples of `align` (the last part takes the rest).
inline std::pair<int64_t, int64_t> Partition(int64_t n, int member, int parts, int64_t align = 1) {
  auto bound = [&](int k) {
    if (k >= parts) return n;
    const int64_t b = n * k / parts / align * align;
    return b < n ? b : n;
  };
  return {bound(member), bound(member + 1)};
}

class SpinTeam {
 public:
  // `size` >= 1 members: the caller and size − 1 helper threads.
  explicit SpinTeam(int size);
  ~SpinTeam();
  SpinTeam(const SpinTeam&) = delete;
  SpinTeam& operator=(const SpinTeam&) = delete;

  int size() const { return size_; }

  // fn(part, size) for every part; no allocation.
  template <class F>
  void Run(F&& fn) {
    if (size_ == 1) {
      fn(0, 1);
      return;
    }
    using Fn = std::remove_reference_t<F>;
    Dispatch(&fn, [](void* f, int member, int size) { (*static_cast<Fn*>(f))(member, size); });
  }

 private:
  using Call = void (*)(void*, int, int);
  void Dispatch(void* fn, Call call);
  void HelperLoop();
  // Runs unclaimed parts of generation `generation` until none is left.
  void ClaimParts(uint64_t generation, void* fn, Call call);

  int size_;
  std::vector<std::thread> helpers_;
  std::atomic<void*> fn_{nullptr};
  std::atomic<Call> call_{nullptr};
  alignas(64) std::atomic<uint64_t> generation_{0};
  // (generation << 16) | next unclaimed part: a claim succeeds only within its generation.
  alignas(64) std::atomic<uint64_t> claim_{0};
  alignas(64) std::atomic<int> finished_{0};
  alignas(64) std::atomic<int> sleepers_{0};
  std::atomic<bool> stop_{false};
};

}  // namespace neuromod

#endif  // NEUROMOD_CORE_SPIN_TEAM_H_
