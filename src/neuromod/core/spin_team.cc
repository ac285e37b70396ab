#include "neuromod/core/spin_team.h"

#include <chrono>

#include "neuromod/core/error.h"

namespace neuromod {

namespace {
inline void Relax() {
#if defined(__x86_64__)
  __builtin_ia32_pause();
#endif
}
// How long an idle helper spins before it sleeps: long enough to bridge the serial work between
// the passes of a minibatch and between minibatches, short enough that a paused run (environment
// steps, evaluation, checkpoints) does not keep a core busy.
constexpr auto kSpinFor = std::chrono::microseconds(200);
}  // namespace

SpinTeam::SpinTeam(int size) : size_(size) {
  NEUROMOD_CHECK(size >= 1 && size < (1 << 16), "SpinTeam needs 1 to 65535 members, got ", size);
  helpers_.reserve(static_cast<size_t>(size - 1));
  for (int m = 1; m < size; ++m) helpers_.emplace_back([this] { HelperLoop(); });
}

SpinTeam::~SpinTeam() {
  stop_.store(true);
  generation_.fetch_add(1);
  generation_.notify_all();
  for (auto& t : helpers_) t.join();
}

void SpinTeam::ClaimParts(uint64_t generation, void* fn, Call call) {
  uint64_t c = claim_.load(std::memory_order_acquire);
  while ((c >> 16) == (generation & 0xFFFFFFFFFFFFull) && static_cast<int>(c & 0xFFFF) < size_) {
    if (!claim_.compare_exchange_weak(c, c + 1, std::memory_order_acq_rel)) continue;
    call(fn, static_cast<int>(c & 0xFFFF), size_);
    finished_.fetch_add(1, std::memory_order_release);
    c = claim_.load(std::memory_order_acquire);
  }
}

void SpinTeam::Dispatch(void* fn, Call call) {
  const uint64_t generation = generation_.load(std::memory_order_relaxed) + 1;
  fn_.store(fn, std::memory_order_relaxed);
  call_.store(call, std::memory_order_relaxed);
  finished_.store(0, std::memory_order_relaxed);
  claim_.store((generation & 0xFFFFFFFFFFFFull) << 16, std::memory_order_release);
  generation_.store(generation);  // seq_cst: publishes the above, ordered against sleepers_
  if (sleepers_.load() > 0) generation_.notify_all();
  ClaimParts(generation, fn, call);
  for (int spins = 0; finished_.load(std::memory_order_acquire) < size_; ++spins) {
    if (spins < 4096) {
      Relax();
    } else {
      std::this_thread::yield();  // a helper holding a part is not running: let it
    }
  }
}

void SpinTeam::HelperLoop() {
  uint64_t seen = 0;
  while (true) {
    uint64_t g = generation_.load(std::memory_order_acquire);
    if (g == seen) {
      auto start = std::chrono::steady_clock::now();
      for (int spins = 0; (g = generation_.load(std::memory_order_acquire)) == seen; ++spins) {
        if ((spins & 255) != 255) {
          Relax();
          continue;
        }
        const auto idle = std::chrono::steady_clock::now() - start;
        if (idle > kSpinFor) {
          sleepers_.fetch_add(1);
          generation_.wait(seen);  // returns once the generation differs from `seen`
          sleepers_.fetch_sub(1);
          start = std::chrono::steady_clock::now();
        } else if (idle > kSpinFor / 8) {
          std::this_thread::yield();  // on a busy machine, others may need this core
        }
      }
    }
    seen = g;
    if (stop_.load()) return;
    void* fn = fn_.load(std::memory_order_relaxed);
    const Call call = call_.load(std::memory_order_relaxed);
    ClaimParts(g, fn, call);
  }
}

}  // namespace neuromod
