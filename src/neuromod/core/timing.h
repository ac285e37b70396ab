// Wall-clock seconds for the runs' timing columns (infrastructure; no thesis section).
#ifndef NEUROMOD_CORE_TIMING_H_
#define NEUROMOD_CORE_TIMING_H_

#include <chrono>

namespace neuromod {

// Seconds of std::chrono::steady_clock elapsed since `start`.
inline double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace neuromod

#endif  // NEUROMOD_CORE_TIMING_H_
